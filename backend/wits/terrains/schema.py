"""Pydantic models of the terrain resources (docs/design.md §8.2, docs/tiles.md): what a terrain is
asked with and answered as; the generated JSON Schemas come from these."""
from __future__ import annotations

from datetime import datetime
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator

from ..traverse.settings import JsonInt, StrictIn as _In
from ..validation import NO_NUL


# What one request may ask the generator for. Its rocks grow with the area: 100 m takes 0.2 s here,
# 500 m at 0.2 m 4 s, and 1863 m (allowed before) 92 s, holding a worker all that time.
MAX_SYNTHETIC_M = 500.0
MAX_SYNTHETIC_SIDE = 4096  # cells a side: 16.8 M cells, 67 MB of float32


class SyntheticTerrainIn(_In):
    name: str = Field("Synthetic Mars terrain", min_length=1, max_length=200, pattern=NO_NUL)
    seed: JsonInt = Field(0, ge=0, le=2**31 - 1)
    size_m: float = Field(100.0, gt=1, le=MAX_SYNTHETIC_M, description="side of the square terrain [m]")
    cell_size: float = Field(0.1, ge=0.02, le=10, description=f"cell side [m]; size_m / cell_size is at most "
                                                              f"{MAX_SYNTHETIC_SIDE} cells")

    @field_validator("cell_size")
    @classmethod
    def _cells(cls, cell_size: float, info: ValidationInfo) -> float:
        size = info.data.get("size_m")  # absent when size_m itself was refused
        if size is not None and size / cell_size > MAX_SYNTHETIC_SIDE + 0.5:
            raise ValueError(f"size_m / cell_size is {size / cell_size:.0f} cells a side; one request makes at "
                             f"most {MAX_SYNTHETIC_SIDE}: choose a larger cell_size")
        return cell_size


class TilesInfo(BaseModel):
    """Where a ready terrain's tiles are (docs/tiles.md); the URLs carry its content version."""

    tile_size: int = 256
    minzoom: int
    maxzoom: int
    height_zoom: int
    layers: list[Literal["ortho", "hillshade"]]
    formats: dict[str, str]
    tms: str
    image: str
    heights: str


class TileMatrix(BaseModel):
    """One zoom level of a :class:`TileMatrixSet` (OGC Two Dimensional Tile Matrix Set, JSON encoding)."""

    model_config = ConfigDict(extra="allow")
    id: str
    scaleDenominator: float
    cellSize: float
    cornerOfOrigin: Literal["topLeft", "bottomLeft"] = "topLeft"
    pointOfOrigin: tuple[float, float]
    tileWidth: int
    tileHeight: int
    matrixWidth: int
    matrixHeight: int


class TileMatrixSet(BaseModel):
    """A terrain's tile grid in its own CRS (``GET /api/terrains/{id}/v/{version}/tilematrixset``)."""

    model_config = ConfigDict(extra="allow")
    id: str
    title: str | None = None
    crs: dict = Field(description="the CRS: {uri} or {wkt: PROJJSON}")
    orderedAxes: list[str] | None = None
    tileMatrices: list[TileMatrix]


class TerrainOut(BaseModel):
    id: int
    name: str
    kind: Literal["synthetic", "upload", "file"]
    params: dict
    info: dict
    created_at: datetime
    status: Literal["preparing", "ready", "failed"]
    progress: float = Field(ge=0, le=1, description="0..1 while preparing, 1 when ready")
    error: str | None = Field(description="why the preparation failed (names the input), else null")
    version: str = Field(pattern=r"^[0-9a-f]{16}$", description="content version; tile URLs carry it")
    tiles: TilesInfo | None = Field(description="null unless ready")
    job_id: int | None = Field(None, description="the job preparing its files (GET /api/jobs/{id} for whoever "
                                                 "added it; DELETE cancels), if one did")


class RegisterTerrainIn(_In):
    """``POST /api/terrains/register``: files already on the server (under WITS_TERRAIN_ROOTS) or in S3."""

    name: str = Field(min_length=1, max_length=200, pattern=NO_NUL)
    dem: str = Field(min_length=1, max_length=4096, pattern=NO_NUL,
                     description="absolute server path or s3://bucket/key of the DEM")
    ortho: str | None = Field(None, min_length=1, max_length=4096, pattern=NO_NUL,
                              description="absolute server path or s3://bucket/key of the orthoimage")
    copy_files: bool = Field(False, alias="copy", description="copy the files into the data directory")
