"""What each kind of job does (plans/jobs.py): a function of the job's context and parameters that
returns the job's result, calling ``ctx.progress(fraction)`` as it goes (where a cancel takes effect).
"""
from __future__ import annotations

from ..storage import plans as store
from ..terrain import Terrain
from ..terrain.published import prepare_version
from .terrains import describe
from .versions import record_version


def synthetic_terrain(ctx, params: dict) -> dict:
    """Generate the terrain (the first 40 %), prepare its tiles (the rest), then record it as ready.

    The generator has no steps of its own: a cancel during it takes effect when it is done.
    """
    terrain = Terrain.synthetic(seed=params["seed"], size_m=params["size_m"], cell_size=params["cell_size"])
    ctx.progress(0.4)
    kept = {k: params[k] for k in ("seed", "size_m", "cell_size")}
    version = record_version("synthetic", kept, None, None)
    prepare_version(terrain, ctx.data_dir, version, progress=lambda f: ctx.progress(0.4 + 0.6 * f))
    ctx.progress(1.0)
    with ctx.sessions.begin() as db:
        record = store.add_terrain(db, name=params["name"], kind="synthetic", params=kept, info=describe(terrain),
                                   created_by=ctx.user_id, status="ready", progress=1.0, version=version)
        return {"terrain_id": record.id}


KINDS = {"synthetic_terrain": synthetic_terrain}
