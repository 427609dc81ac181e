"""The command sequence (docs/commands.md): what a plan asks the rover to do, one primitive at a time.

Per leg of the route, a turn in place to the leg's heading, then a straight drive along it; each
command with its predicted start and end pose, its duration at the rover's nominal rates and the
checks it passes or fails. One pydantic model is the format's only source: the API answers with it,
``wits.Client`` parses with it, and ``scripts/gen_schemas.py`` writes its JSON Schema.
"""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

FORMAT = "wits.commands/1"
HazardClass = Literal["safe", "risky", "collision"]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True, strict=True)


class CommandPose(_Model):
    """Where the rover is predicted to be, facing which way, and when."""

    x: float = Field(description="easting of the body origin, world frame [m]")
    y: float = Field(description="northing of the body origin, world frame [m]")
    heading_deg: float = Field(ge=0, lt=360, description="compass heading, clockwise from north [deg]")
    t_s: float = Field(ge=0, description="time from the start of the sequence [s]")


class Check(_Model):
    """One check of a command: ``hazard_margin`` (passed: the command's class is safe) or ``pose_limits``
    (passed: no pose flag raised)."""

    name: Literal["hazard_margin", "pose_limits"]
    passed: bool
    detail: str = Field(description="what was found, in words")


# The Python name; CommandPose in the JSON Schemas, whose Pose is the frontend's own (samples.ts).
Pose = CommandPose


class _Command(_Model):
    kind: Literal["turn", "drive"]  # first in the JSON; each kind narrows it
    index: int = Field(ge=0, description="position in the sequence, from 0")
    leg: int = Field(ge=0, description="the route leg (waypoint leg to leg + 1) this command serves, from 0")
    start: CommandPose
    end: CommandPose
    duration_s: float = Field(ge=0, description="at the rover's nominal speed or turn rate [s]")
    hazard_class: HazardClass = Field(description="the worst class over the command (the turn's sweep, the "
                                                  "drive's samples)")
    margin_m: float | None = Field(description="smallest margin to a hazard zone [m]; null: no hazard zones")
    flags: list[str] = Field(description="pose flags raised anywhere in the command (docs/design.md §5.4)")
    checks: list[Check]


class TurnCommand(_Command):
    """A turn in place about the body origin, the short way round."""

    kind: Literal["turn"]
    waypoint: int = Field(ge=0, description="the waypoint (kept after duplicates are dropped) it turns at")
    angle_deg: float = Field(gt=-180, le=180, description="signed turn, > 0 clockwise (docs/design.md §3.4)")
    direction: Literal["clockwise", "counterclockwise"]
    rate_deg_s: float = Field(gt=0, description="turn rate [deg/s]")


class DriveCommand(_Command):
    """A straight drive along the leg, forwards."""

    kind: Literal["drive"]
    distance_m: float = Field(gt=0, description="length of the leg [m]")
    speed_mps: float = Field(gt=0, description="drive speed [m/s]")


Command = Annotated[TurnCommand | DriveCommand, Field(discriminator="kind")]


class Totals(_Model):
    """The sequence summed up."""

    distance_m: float = Field(ge=0, description="sum of the drives' distances [m]")
    turn_deg: float = Field(ge=0, description="sum of the turns' |angle_deg| [deg]")
    duration_s: float = Field(ge=0, description="sum of the commands' durations [s]")
    worst_class: HazardClass
    commands: int = Field(ge=0)
    turns: int = Field(ge=0)
    drives: int = Field(ge=0)
    failed_checks: int = Field(ge=0, description="checks not passed, over all commands")


class RoutePoint(_Model):
    x: float
    y: float


class CommandSequence(_Model):
    """A plan's route as rover commands (docs/commands.md).

    Examples
    --------
    >>> import numpy as np, wits
    >>> from wits.commands import sequence_for
    >>> flat = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1)
    >>> seq = sequence_for(flat, "m2020", [(5, 5), (5, 15), (15, 15)], step=0.5, start_heading_deg=0)
    >>> [(c.kind, round(c.duration_s, 1)) for c in seq.commands]
    [('drive', 238.1), ('turn', 65.1), ('drive', 238.1)]
    >>> seq.primitives()[1]
    {'kind': 'turn', 'angle_deg': 90.0, 'rate_deg_s': 1.382}
    """

    format: Literal["wits.commands/1"] = FORMAT
    plan_id: int | None = Field(None, description="the stored plan, if the sequence is one's")
    revision: int | None = Field(None, description="the plan revision the sequence was made from")
    rover: str = Field(description="the rover's key")
    drive_speed_mps: float = Field(gt=0, description="the speed every drive uses [m/s]")
    turn_rate_deg_s: float = Field(gt=0, description="the rate every turn uses [deg/s]")
    start_heading_deg: float | None = Field(description="the heading the rover starts at; null: facing the first "
                                                        "leg")
    waypoints: list[RoutePoint] = Field(description="the route: the plan's waypoints, consecutive duplicates dropped")
    start: CommandPose
    end: CommandPose
    commands: list[Command]
    totals: Totals

    def primitives(self) -> list[dict]:
        """The commands as the simulated rover takes them (``wits.physics.drive``, docs/commands.md):
        ``{"kind": "turn", "angle_deg", "rate_deg_s"}`` and ``{"kind": "drive", "distance_m", "speed_mps"}``."""
        out = []
        for c in self.commands:
            if c.kind == "turn":
                out.append({"kind": "turn", "angle_deg": c.angle_deg, "rate_deg_s": c.rate_deg_s})
            else:
                out.append({"kind": "drive", "distance_m": c.distance_m, "speed_mps": c.speed_mps})
        return out
