"""What each kind of job does (jobs/queue.py): a function of the job's context and parameters that
returns the job's result, calling ``ctx.progress(fraction)`` as it goes (where a cancel takes effect).
"""
from __future__ import annotations

from ..errors import NotFoundError, TerrainError
from ..storage import jobs as jobs_store
from ..storage import plans as store
from ..terrain import Terrain
from ..terrain.published import prepare_version
from ..terrains.presentation import describe
from ..terrains.versions import record_version


def synthetic_terrain(ctx, params: dict) -> dict:
    """Generate the terrain (the first 40 %, in steps where a cancel lands), prepare its tiles (the rest),
    then record it as ready."""
    terrain = Terrain.synthetic(seed=params["seed"], size_m=params["size_m"], cell_size=params["cell_size"],
                                progress=lambda f: ctx.progress(0.4 * f))
    ctx.progress(0.4)
    kept = {k: params[k] for k in ("seed", "size_m", "cell_size")}
    version = record_version("synthetic", kept, None, None)
    prepare_version(terrain, ctx.data_dir, version, progress=lambda f: ctx.progress(0.4 + 0.6 * f))
    ctx.progress(1.0)
    with ctx.sessions.begin() as db:
        record = store.add_terrain(db, name=params["name"], kind="synthetic", params=kept, info=describe(terrain),
                                   created_by=ctx.user_id, status="ready", progress=1.0, version=version)
        return {"terrain_id": record.id}


def _with_plan(ctx, work):
    """``work(db, plan, runner, progress)`` on the job's plan as it is when the job runs (read in one
    transaction); the work's own progress fills 0.2–1."""
    runner = ctx.runner.plans
    with ctx.sessions.begin() as db:
        plan_id = jobs_store.get_job(db, ctx.job_id).plan_id
        if plan_id is None:
            raise NotFoundError("the job's plan was deleted", field="plan_id")
        plan = store.get_plan(db, plan_id)
        runner.terrain(db, plan.terrain_id)
        ctx.progress(0.2)  # the terrain is loaded: the rest is the work itself
        result = work(db, plan, runner, lambda f: ctx.progress(0.2 + 0.79 * f)).model_dump(mode="json")
    ctx.progress(1.0)  # a cancel asked during the work takes effect here: its result is not kept
    return result


def detect(ctx, params: dict) -> dict:
    """Hazards the plan's terrain suggests for its rover (nothing is stored): the ``DetectOut``."""
    from ..plans.detection import DetectIn

    return _with_plan(ctx, lambda db, plan, runner, progress: runner.detect(db, plan, DetectIn(**params), progress))


def repair(ctx, params: dict) -> dict:
    """A safe path for the plan (nothing is stored): the ``Proposal``, to accept at its revision."""
    from ..plans.repair import RepairIn

    return _with_plan(ctx, lambda db, plan, runner, progress: runner.repair(db, plan, RepairIn(**params), progress))


def prepare_terrain(ctx, params: dict) -> dict:
    """A terrain record's tile files; a failure fails the job with the record's reason."""
    from .runner import Stopped
    from ..terrains.preparation import prepare_record

    terrain_id = params["terrain_id"]
    status = prepare_record(ctx.sessions, ctx.data_dir, terrain_id, progress=ctx.progress, pass_through=(Stopped,))
    if status != "ready":
        with ctx.sessions() as db:
            raise TerrainError(store.get_terrain(db, terrain_id).error or "the preparation failed", field="terrain_id")
    return {"terrain_id": terrain_id}


def drive(ctx, params: dict) -> dict:
    """Drive revision ``params["revision"]`` of plan ``params["plan_id"]`` (sent: jobs/drives.py) on the
    simulated rover and store its telemetry as the plan's drive, which makes the plan executed
    (plans/status.py ``mark_executed``): jobs/simulated_drive.py."""
    from .simulated_drive import run

    return run(ctx, params)


KINDS = {"synthetic_terrain": synthetic_terrain, "detect": detect, "repair": repair,
         "prepare_terrain": prepare_terrain, "drive": drive}
