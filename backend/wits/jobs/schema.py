"""What a job is, as the API takes and answers it (jobs/queue.py stores them, jobs/runner.py runs
them): the kinds with their caps, and the job resource. No storage here: the Python client shares these models."""
from __future__ import annotations

from datetime import datetime
from typing import Annotated, Literal, Union

from pydantic import BaseModel, Field, ValidationInfo, field_validator

from ..traverse.settings import JsonInt, StrictIn
from ..plans.detection import DetectIn
from ..plans.repair import RepairIn
from ..plans.status_schema import PlanStatus
from ..validation import NO_NUL

JOB_MAX_SYNTHETIC_M = 2000.0
JOB_MAX_SYNTHETIC_SIDE = 8192  # cells a side: 67 M cells, 268 MB of float32


class SyntheticTerrainJob(StrictIn):
    """A synthetic terrain too big for one request (up to 2000 m and 8192 cells a side), with its tiles."""

    kind: Literal["synthetic_terrain"]
    name: str = Field("Synthetic Mars terrain", min_length=1, max_length=200, pattern=NO_NUL)
    seed: JsonInt = Field(0, ge=0, le=2**31 - 1)
    size_m: float = Field(gt=1, le=JOB_MAX_SYNTHETIC_M, description="side of the square terrain [m]")
    cell_size: float = Field(0.1, ge=0.02, le=10, description=f"cell side [m]; size_m / cell_size is at most "
                                                              f"{JOB_MAX_SYNTHETIC_SIDE} cells")

    @field_validator("cell_size")
    @classmethod
    def _cells(cls, cell_size: float, info: ValidationInfo) -> float:
        size = info.data.get("size_m")
        if size is not None and size / cell_size > JOB_MAX_SYNTHETIC_SIDE + 0.5:
            raise ValueError(f"size_m / cell_size is {size / cell_size:.0f} cells a side; a job makes at most "
                             f"{JOB_MAX_SYNTHETIC_SIDE}: choose a larger cell_size")
        return cell_size


class DetectJob(DetectIn):
    """``POST /api/plans/{plan_id}/detect`` as a job: hazards the plan's terrain suggests (a whole mission
    DEM takes minutes). The result is the ``DetectOut``; its progress is on the plan's event socket."""

    kind: Literal["detect"]
    plan_id: JsonInt = Field(ge=1)


class RepairJob(StrictIn):
    """``POST /api/plans/{plan_id}/repair`` as a job: a safe path over a big area. The result is the ``Proposal``."""

    kind: Literal["repair"]
    plan_id: JsonInt = Field(ge=1)
    keep_waypoints: bool = RepairIn.model_fields["keep_waypoints"]


class PrepareTerrainJob(StrictIn):
    """A terrain's tile files (pyramid, overhead and 3D tiles). Uploading or registering a terrain starts
    one (``TerrainOut.job_id``); this starts it again for a terrain whose preparation failed or was
    cancelled. The result is ``{terrain_id}``."""

    kind: Literal["prepare_terrain"]
    terrain_id: JsonInt = Field(ge=1)


class DriveJob(StrictIn):
    """An approved revision of a plan driven by the rover (the simulated one: wits.physics), its telemetry
    stored as the plan's drive. Made only by sending the plan (``POST /api/plans/{id}/send``, which
    checks its approval: docs/approval.md), so not one of :data:`JobIn`'s kinds."""

    kind: Literal["drive"]
    plan_id: JsonInt = Field(ge=1)
    revision: JsonInt = Field(ge=1, description="the revision sent: the approved one")


JobIn = Annotated[Union[SyntheticTerrainJob, DetectJob, RepairJob, PrepareTerrainJob], Field(discriminator="kind")]

# The role each kind needs: that of the same work done at once (on the job's plan, for a plan's job).
ROLE_OF_KIND = {"synthetic_terrain": "planner", "detect": "scientist", "repair": "scientist",
                "prepare_terrain": "planner", "drive": "planner"}
PLAN_KINDS = ("detect", "repair")


class JobOut(BaseModel):
    """A job: ``state`` queued → running → done | failed | cancelled, with ``progress`` 0–1 while it runs."""

    id: int
    kind: str
    state: Literal["queued", "running", "done", "failed", "cancelled"]
    progress: float = Field(ge=0, le=1)
    params: dict
    result: dict | None = Field(description="what it made (e.g. {terrain_id}), once done")
    result_url: str | None = Field(description="the API path of what it made, once done")
    error: str | None = Field(description="why it failed")
    cancel_requested: bool
    attempts: int = Field(description="how many times a runner started it (a job whose runner died is run again)")
    plan_id: int | None
    runner: str | None = Field(description="the runner holding it, '<pid>-<suffix>' (which process runs it)")
    created_at: datetime
    started_at: datetime | None
    finished_at: datetime | None


class DriveSent(BaseModel):
    """What sending a plan answers (202, ``Location``: the job): its status now ``sent``, and the drive job."""

    status: PlanStatus
    job: JobOut
