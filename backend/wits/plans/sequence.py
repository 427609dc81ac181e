"""A stored plan's command sequence (docs/commands.md): its route, rover, hazards and settings at its
current revision, simulated as :mod:`wits.plans.running` simulates them and cut into commands by
:mod:`wits.commands`.
"""
from __future__ import annotations

from typing import NamedTuple

from ..commands.build import build_sequence
from ..commands.schema import CommandSequence
from ..errors import InputError
from .inputs import inputs_of


def plan_sequence(runner, db, plan) -> CommandSequence:
    """The command sequence of ``plan`` (a stored plan record) at its current revision.

    ``runner`` is the application's :class:`~wits.plans.running.PlanRunner` (its terrain cache). A
    plan without a route (fewer than two waypoints) is an :class:`~wits.InputError` naming
    ``waypoints``; a rover without a nominal speed one naming ``rover.drive_speed_mps``.

    Examples
    --------
    >>> plan_sequence(runner, db, plan).totals.duration_s            # doctest: +SKIP
    714.2
    """
    inputs = inputs_of(plan)
    if len(inputs.waypoints) < 2:
        raise InputError(f"plan {plan.id} has {len(inputs.waypoints)} waypoint(s): a command sequence needs a "
                         "route of at least two", field="waypoints")
    # Cut from the simulation the plan shows (made once per revision and cached): the sequence, the web
    # app's path and a drive's comparison all read one simulation, and asking for it costs no new one.
    run = runner.simulation(db, plan)
    return build_sequence(_Simulated(run.columns, run.rest["turns"]), inputs.rover, inputs.waypoints,
                          inputs.settings.start_heading_deg, plan_id=plan.id, revision=plan.revision)


class _Simulated(NamedTuple):
    """What :func:`~wits.commands.build_sequence` reads of a simulation, from a cached run."""

    samples: dict
    turns: list
