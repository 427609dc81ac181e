"""Client method for a plan's command sequence (docs/commands.md)."""
from __future__ import annotations

from ..commands.schema import CommandSequence
from ..errors import InputError
from .http import Transport

FORMATS = ("json", "ros_path", "nav2")


class SequenceMethods:
    _t: Transport

    def plan_sequence(self, plan_id: int, format: str | None = None) -> CommandSequence | str:
        """The plan's command sequence at its current revision.

        ``format`` None or ``"json"``: the :class:`~wits.commands.CommandSequence` (its ``revision`` says
        which revision it is of); ``"ros_path"`` (a ROS 2 ``nav_msgs/msg/Path``) or ``"nav2"`` (the goal of
        nav2's ``FollowWaypoints``): that YAML text. A plan with fewer than two waypoints is an
        :class:`~wits.InputError` naming ``waypoints``.

        Examples
        --------
        >>> seq = client.plan_sequence(plan.id)                              # doctest: +SKIP
        >>> [(c.kind, round(c.duration_s)) for c in seq.commands]             # doctest: +SKIP
        [('drive', 238), ('turn', 65), ('drive', 238)]
        """
        kind = "json" if format is None else format
        if kind not in FORMATS:
            raise InputError(f"must be one of {', '.join(FORMATS)}, got {format!r}", field="format")
        response = self._t.request("GET", f"/api/plans/{int(plan_id)}/sequence", params={"format": kind})
        if kind == "json":
            return CommandSequence.model_validate_json(response.content)
        return response.text
