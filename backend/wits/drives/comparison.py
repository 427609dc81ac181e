"""A stored drive against its plan: the plan as it was at the drive's revision, simulated and cut into
its command sequence, compared with the telemetry by :func:`wits.residuals.compare`."""
from __future__ import annotations

import numpy as np

from ..plans.columnar import columns_to_arrow
from ..plans.history import at_revision
from ..plans.sequence import plan_sequence
from ..residuals import RESIDUALS, Schedule, compare
from ..residuals.compare import Comparison
from ..rovers import resolve
from ..plans.inputs import rover_of
from ..slip import odometry
from .schema import DriveComparison, ResidualStats
from .service import telemetry_of


def planned_parts(db, runner, plan, revision: int):
    """The plan at ``revision`` (a past record), its simulation's sample columns and its command sequence
    (cut from that same simulation, simulated once per revision)."""
    past = plan if revision == plan.revision else at_revision(db, plan, revision)  # no replay of the log for now
    return past, runner.simulation(db, past).columns, plan_sequence(runner, db, past)


def schedule_of(sequence) -> Schedule:
    """The :class:`~wits.residuals.Schedule` of a :class:`~wits.commands.CommandSequence`: where its
    commands have the rover at each time."""
    return Schedule.from_commands([c.model_dump() for c in sequence.commands], start_heading_deg=sequence.start.heading_deg)


def comparison_of(db, runner, plan, drive_id: int) -> tuple[object, Comparison, object]:
    """``(drive, comparison, sequence)`` of a stored drive of ``plan``, against the revision it executed."""
    drive, tel = telemetry_of(db, plan, drive_id)
    past, samples, sequence = planned_parts(db, runner, plan, drive.plan_revision)
    schedule = schedule_of(sequence)
    executed = tel.columns(only_present=True)
    # The wheels' own odometry, where the telemetry has their rates, is what the rover believed; the
    # schedule's time only where it has not (docs/telemetry.md "Comparison").
    progress = odometry(executed, resolve(rover_of(past)).wheel_radius)
    return drive, compare(executed, samples, schedule, progress=progress), sequence


def _answer(drive, plan, result, sequence, columns) -> DriveComparison:
    return DriveComparison(drive_id=drive.id, plan_id=plan.id, plan_revision=drive.plan_revision,
                           distance_m=drive.distance_m, planned_distance_m=sequence.totals.distance_m,
                           summary={name: ResidualStats(**result.summary[name]) for name in RESIDUALS},
                           final=result.final, columns=columns)


def drive_comparison(db, runner, plan, drive_id: int) -> DriveComparison:
    """The :class:`DriveComparison` answer: per residual its RMS, maximum and samples, the final error,
    and the residual columns over distance (NaN as null)."""
    drive, result, sequence = comparison_of(db, runner, plan, drive_id)
    columns = {name: [None if not np.isfinite(v) else round(float(v), 6) for v in values]
               for name, values in result.columns.items()}
    return _answer(drive, plan, result, sequence, columns)


def comparison_arrow(db, runner, plan, drive_id: int) -> bytes:
    """The same as an Arrow IPC stream (plans/columnar.py): the residual columns one record batch, the
    rest of the answer in the schema metadata ``wits:document`` with ``columns`` null."""
    drive, result, sequence = comparison_of(db, runner, plan, drive_id)
    document = _answer(drive, plan, result, sequence, {}).model_dump(mode="json") | {"columns": None}
    return columns_to_arrow({k: np.round(v, 6) for k, v in result.columns.items()}, document, ("columns",))
