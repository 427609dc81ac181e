"""The API form of a plan's executed drives (docs/telemetry.md, "REST"): one model each, as the
routes answer them and :class:`wits.Client` reads them."""
from __future__ import annotations

from datetime import datetime

from pydantic import BaseModel, Field


class DrivePose(BaseModel):
    """Where the rover was at one sample (docs/design.md §3.2, §3.4)."""

    t_s: float
    x: float
    y: float
    heading_deg: float


class Drive(BaseModel):
    """One executed drive of a plan, without its columns (a list entry; ``GET …/drives``)."""

    id: int
    plan_id: int
    plan_revision: int = Field(description="the plan revision it executed: the one sent, else the plan's revision "
                                           "when it was stored")
    name: str
    sol: int | None
    source: str = Field(description="what produced it, as the importer said (e.g. 'rover', 'simulation', "
                                    "'field test')")
    format: str = Field(description="what it was read from: csv, jsonl, rosbag2, or columns (the simulator)")
    samples: int
    duration_s: float
    distance_m: float = Field(description="the horizontal distance driven: the sum of the steps between samples")
    start: DrivePose
    end: DrivePose
    column_names: list[str] = Field(description="the columns it has values in (docs/telemetry.md)")
    created_by: str
    created_at: datetime


class DriveDetail(Drive):
    """A drive with its columns (``GET …/drives/{id}``): each column it has, one value per sample, null
    where it had none. As an Arrow IPC stream with ``Accept: application/vnd.apache.arrow.stream``."""

    columns: dict[str, list[float | None]]


class DriveDeleted(BaseModel):
    deleted: int = Field(description="the id of the drive deleted")
