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


class ResidualStats(BaseModel):
    """One residual over a drive: null when it is defined nowhere (a column the telemetry lacks)."""

    rms: float | None
    max_abs: float | None
    samples: int


class PlacePose(BaseModel):
    x: float
    y: float
    heading_deg: float


class FinalError(BaseModel):
    """Where the drive ended against where its plan ends, in the frame of the plan's last heading."""

    position_error_m: float
    along_m: float = Field(description="> 0: beyond the plan's end along its last heading; < 0: short of it")
    cross_m: float = Field(description="> 0: left of the plan's last heading")
    heading_deg: float = Field(description="executed minus planned final heading, in (-180, 180]")
    executed: PlacePose
    predicted: PlacePose


class DriveComparison(BaseModel):
    """Predicted against executed (``GET …/drives/{id}/comparison``; docs/telemetry.md "Comparison"):
    residual = executed − predicted, over the executed samples."""

    drive_id: int
    plan_id: int
    plan_revision: int = Field(description="the revision compared against: the one the drive executed")
    distance_m: float = Field(description="the distance driven")
    planned_distance_m: float = Field(description="the sum of the sequence's drives")
    summary: dict[str, ResidualStats] = Field(description="per residual: along_m, cross_m, heading_deg, pitch_deg, "
                                                          "roll_deg, rocker_left_deg, rocker_right_deg, bogie_left_deg, "
                                                          "bogie_right_deg")
    final: FinalError
    columns: dict[str, list[float | None]] = Field(description="t_s, s (the distance along the plan) and each residual")


class SlipCoefficients(BaseModel):
    """slip(θ) = a + b·θ⁺ + c·θ⁺² + d·θ⁻ + e·θ⁻², θ the slope along the heading in degrees (+ uphill)."""

    a: float
    b: float
    c: float
    d: float
    e: float
    sigma: float = Field(description="spread of the measured slip about the model")
    samples: int
    slope_min_deg: float
    slope_max_deg: float


class SlipFit(BaseModel):
    """The slip model of a rover on a terrain, fitted from its stored drives (``GET …/slip``)."""

    terrain_id: int
    rover: str
    drives: int = Field(description="the drives it was fitted on")
    fitted: bool = Field(description="false: too few measurements; the model is no slip and the growth the default")
    model: SlipCoefficients
    binned: dict[str, list[float]] = Field(description="measured slip per 2° of slope: slope_deg, mean, std, count")
    curve: dict[str, list[float]] = Field(description="the model over the slopes seen: slope_deg, slip")
    growth_along_m2_per_m: float = Field(description="variance growth along the track per metre driven")
    growth_cross_m2_per_m: float = Field(description="variance growth across the track per metre driven")


class Ellipse(BaseModel):
    semi_major_m: float = Field(description="95 %")
    semi_minor_m: float
    major_heading_deg: float = Field(description="compass heading of the major axis, in [0, 180)")


class WaypointPrediction(BaseModel):
    index: int
    planned: dict[str, float]
    predicted: dict[str, float]
    shortfall_m: float = Field(description="expected along-track shortfall so far (slip)")
    slip: float | None = Field(description="the leg's mean predicted slip; null at the start")
    ellipse: Ellipse


class Prediction(BaseModel):
    """Where the rover is expected at each waypoint of the plan, with the slip model (``GET …/prediction``)."""

    plan_id: int
    revision: int
    slip: SlipFit
    waypoints: list[WaypointPrediction]


class TraverseTrack(BaseModel):
    """One executed drive on the campaign's traverse layer (its track thinned to ≤ 2000 points)."""

    drive_id: int
    plan_id: int
    plan_name: str
    name: str
    sol: int | None
    x: list[float]
    y: list[float]


class ContinueIn(BaseModel):
    """``POST …/drives/{id}/continue``: the next plan, starting where the drive ended."""

    name: str | None = Field(None, max_length=200, description="default: the plan's name and 'next'")
