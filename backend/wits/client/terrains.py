"""Client methods for terrains: list, upload (multipart), synthetic, heights, overhead image."""
from __future__ import annotations

import contextlib
import os
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..terrains.schema import TerrainOut
from .http import Transport
from .models import HeightGrid


class TerrainMethods:
    _t: Transport

    def terrains(self) -> list[TerrainOut]:
        return [TerrainOut.model_validate(t) for t in self._t.json("GET", "/api/terrains")]

    def terrain(self, terrain_id: int) -> TerrainOut:
        return TerrainOut.model_validate(self._t.json("GET", f"/api/terrains/{int(terrain_id)}"))

    def upload_terrain(self, name: str, dem: str | os.PathLike, ortho: str | os.PathLike | None = None
                       ) -> TerrainOut:
        """Planner: upload a DEM file (GeoTIFF/COG, PDS3 ``.IMG``, ISIS3 ``.cub``) and optionally an ortho.

        The files stream from disk; the server opens them as terrain before it
        records anything and refuses one it cannot use (:class:`~wits.InputError`).
        """
        paths = {"dem": Path(dem), **({"ortho": Path(ortho)} if ortho is not None else {})}
        for field, path in paths.items():
            if not path.is_file():
                raise InputError(f"{path}: no such file", field=field)
        with contextlib.ExitStack() as stack:
            files = {field: (path.name, stack.enter_context(path.open("rb")), "application/octet-stream")
                     for field, path in paths.items()}
            body = self._t.json("POST", "/api/terrains", data={"name": name}, files=files)
        return TerrainOut.model_validate(body)

    def synthetic_terrain(self, name: str = "Synthetic Mars terrain", *, seed: int = 0, size_m: float = 100.0,
                          cell_size: float = 0.1) -> TerrainOut:
        """Planner: a stored synthetic Mars-like terrain, the same as ``wits.Terrain.synthetic(seed, ...)``."""
        body = {"name": name, "seed": seed, "size_m": size_m, "cell_size": cell_size}
        return TerrainOut.model_validate(self._t.json("POST", "/api/terrains/synthetic", json=body))

    def heights(self, terrain_id: int, level: int | None = None) -> HeightGrid:
        """One level of the terrain's height pyramid (0 = full resolution; default the coarsest)."""
        params = {"level": int(level)} if level is not None else {}
        r = self._t.request("GET", f"/api/terrains/{int(terrain_id)}/heights", params=params)
        rows, cols = (int(v) for v in r.headers["X-Shape"].split(","))
        dx, dy = (float(v) for v in r.headers["X-Cell-Size"].split(","))
        x0, y0 = (float(v) for v in r.headers["X-Origin"].split(","))
        levels = int(r.headers["X-Levels"])
        z = np.frombuffer(r.content, dtype="<f4").reshape(rows, cols)
        return HeightGrid(z=z, cell_size=(dx, dy), origin=(x0, y0), level=levels - 1 if level is None else level,
                          levels=levels)

    def image(self, terrain_id: int, max_size: int | None = None) -> bytes:
        """The overhead view as PNG bytes (the ortho, or one synthesized from the DEM)."""
        params = {"max_size": int(max_size)} if max_size is not None else {}
        return self._t.request("GET", f"/api/terrains/{int(terrain_id)}/image", params=params).content
