"""A stored plan's command sequence (docs/commands.md): its route, rover, hazards and settings at its
current revision, simulated as :mod:`wits.plans.running` simulates them and cut into commands by
:mod:`wits.commands`.
"""
from __future__ import annotations

from ..commands.build import sequence_for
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
    return sequence_for(runner.terrain(db, plan.terrain_id), inputs.rover, inputs.waypoints, inputs.hazards,
                        plan_id=plan.id, revision=plan.revision, **inputs.engine_kwargs())
