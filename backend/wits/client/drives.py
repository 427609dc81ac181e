"""Client methods for a plan's executed drives (docs/telemetry.md): import a telemetry file (CSV, JSON
lines, a ROS 2 bag), list the drives, read one's columns (numpy, through Arrow), delete one; compare one
with its plan, the slip model and the predicted waypoints, continue from one (design.md §11)."""
from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ..drives.schema import Drive, DriveComparison, DriveDeleted, Prediction, SlipFit, TraverseTrack
from ..errors import InputError, ServerError
from ..plans.columnar import MEDIA_TYPE as ARROW
from ..plans.columnar import read_arrow
from ..plans.schema import Plan
from ..telemetry import Telemetry
from .http import Transport

SUFFIXES = {"csv": ".csv", "jsonl": ".jsonl", "rosbag2": ".db3"}
MEDIA = {".csv": "text/csv", ".jsonl": "application/x-ndjson", ".ndjson": "application/x-ndjson",
         ".db3": "application/octet-stream", ".mcap": "application/octet-stream"}


@dataclass(frozen=True)
class DriveColumns:
    """A stored drive (``drive``) and its telemetry: ``telemetry`` (numpy columns, every column of
    docs/telemetry.md, NaN where the drive has none) and ``table`` (the pyarrow Table as it came)."""

    drive: Drive
    telemetry: Telemetry
    table: object

    def __getitem__(self, name: str):
        return self.telemetry[name]


def joint_map_text(joint_map) -> str | None:
    """A joint map (``{joint: "column" | "-column"}`` or its text) as the API takes it.

    Examples
    --------
    >>> joint_map_text({"rocker_l": "rocker_left_deg", "drive_rf": "-wheel_rate_right_front_deg_s"})
    'rocker_l=rocker_left_deg,drive_rf=-wheel_rate_right_front_deg_s'
    """
    if joint_map is None or isinstance(joint_map, str):
        return joint_map
    if not isinstance(joint_map, Mapping):
        raise InputError("must be a mapping {joint name: column} or NAME=COLUMN,... text", field="joint_map")
    return ",".join(f"{name}={column}" for name, column in joint_map.items())


class DriveMethods:
    _t: Transport

    def import_drive(self, plan_id: int, file, *, name: str | None = None, sol: int | None = None,
                     source: str | None = None, format: str | None = None, odometry_topic: str | None = None,
                     joint_topic: str | None = None, joint_map=None, filename: str | None = None) -> Drive:
        """Scientist: store a telemetry file (a path, or bytes with ``filename`` or ``format``) as an
        executed drive of the plan. A bad row raises :class:`~wits.errors.ImportRowsError` naming the
        line; a bag without its topics :class:`~wits.InputError` naming the topic; nothing is stored."""
        if isinstance(file, (bytes, bytearray)):
            if filename is None and format is None:
                raise InputError("bytes need a filename= (its ending tells the format) or a format=", field="file")
            data, shown = bytes(file), filename or "telemetry" + SUFFIXES.get(format, "")
        else:
            path = Path(os.fspath(file))
            if not path.is_file():
                raise InputError(f"{path}: no such file", field="file")
            data, shown = path.read_bytes(), filename or path.name
        fields = {"name": name, "sol": None if sol is None else str(int(sol)), "source": source, "format": format,
                  "odometry_topic": odometry_topic, "joint_topic": joint_topic, "joint_map": joint_map_text(joint_map)}
        media = MEDIA.get(Path(shown).suffix.lower(), "application/octet-stream")
        body = self._t.json("POST", f"/api/plans/{int(plan_id)}/drives", files={"file": (shown, data, media)},
                            data={k: v for k, v in fields.items() if v is not None})
        return Drive.model_validate(body)

    def drives(self, plan_id: int) -> list[Drive]:
        """The plan's executed drives, oldest first (without their columns)."""
        return [Drive.model_validate(d) for d in self._t.json("GET", f"/api/plans/{int(plan_id)}/drives")]

    def drive(self, plan_id: int, drive_id: int) -> DriveColumns:
        """A drive with its columns, fetched as an Arrow stream: ``.telemetry["x"]`` is a numpy array."""
        import numpy as np

        r = self._t.request("GET", f"/api/plans/{int(plan_id)}/drives/{int(drive_id)}", headers={"Accept": ARROW})
        if not r.headers.get("content-type", "").startswith(ARROW):
            raise ServerError(f"the drive came as {r.headers.get('content-type')}, not an Arrow stream")
        document, _path, table = read_arrow(r.content)
        columns = {name: np.asarray(table.column(name).to_numpy(), dtype=np.float64) for name in table.column_names}
        return DriveColumns(Drive.model_validate({k: v for k, v in document.items() if k != "columns"}),
                            Telemetry.from_columns(columns), table)

    def delete_drive(self, plan_id: int, drive_id: int) -> DriveDeleted:
        """Scientist: delete a drive of the plan (its status stays)."""
        return DriveDeleted.model_validate(self._t.json("DELETE", f"/api/plans/{int(plan_id)}/drives/{int(drive_id)}"))

    def compare_drive(self, plan_id: int, drive_id: int) -> DriveComparison:
        """Predicted against executed: the residuals of a drive against the revision it executed.
        ``numpy.asarray(c.columns["cross_m"], dtype=float)`` gives a residual as an array (NaN for null)."""
        return DriveComparison.model_validate(
            self._t.json("GET", f"/api/plans/{int(plan_id)}/drives/{int(drive_id)}/comparison"))

    def compare_drive_columns(self, plan_id: int, drive_id: int):
        """The same comparison with its residual columns as numpy arrays (NaN where undefined), fetched
        as an Arrow stream: ``(comparison without columns, {name: array}, pyarrow Table)``."""
        import numpy as np

        r = self._t.request("GET", f"/api/plans/{int(plan_id)}/drives/{int(drive_id)}/comparison",
                            headers={"Accept": ARROW})
        if not r.headers.get("content-type", "").startswith(ARROW):
            raise ServerError(f"the comparison came as {r.headers.get('content-type')}, not an Arrow stream")
        document, _path, table = read_arrow(r.content)
        columns = {name: np.asarray(table.column(name).to_numpy(zero_copy_only=False), dtype=np.float64)
                   for name in table.column_names}
        return DriveComparison.model_validate({**document, "columns": {}}), columns, table

    def slip_fit(self, plan_id: int) -> SlipFit:
        """The slip model of the plan's rover on its terrain, fitted from every drive stored there."""
        return SlipFit.model_validate(self._t.json("GET", f"/api/plans/{int(plan_id)}/slip"))

    def prediction(self, plan_id: int) -> Prediction:
        """Each waypoint's expected position with the slip model, and its 95 % ellipse."""
        return Prediction.model_validate(self._t.json("GET", f"/api/plans/{int(plan_id)}/prediction"))

    def continue_from(self, plan_id: int, drive_id: int, name: str | None = None) -> Plan:
        """Planner: the next plan, starting at the drive's executed end pose."""
        body = {} if name is None else {"name": name}
        return Plan.model_validate(self._t.json("POST", f"/api/plans/{int(plan_id)}/drives/{int(drive_id)}/continue",
                                                json=body))

    def traverse(self, terrain_id: int) -> list[TraverseTrack]:
        """Every executed drive on the terrain, labelled by plan and sol."""
        return [TraverseTrack.model_validate(t) for t in self._t.json("GET", f"/api/terrains/{int(terrain_id)}/traverse")]
