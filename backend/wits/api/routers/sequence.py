"""``GET /api/plans/{plan_id}/sequence``: the plan's command sequence, as JSON or for ROS 2 (docs/commands.md)."""
from typing import Annotated, Literal

from fastapi import APIRouter, Query
from fastapi.responses import Response

from ...commands.ros import EXPORTS
from ...commands.schema import CommandSequence
from ...plans.sequence import plan_sequence
from ..deps import DbSession, PlanDep, Runner

router = APIRouter(tags=["sequence"])

SequenceFormat = Literal["json", "ros_path", "nav2"]
_YAML = {200: {"content": {"application/yaml": {"schema": {
    "type": "object", "description": "a YAML mapping; format=ros_path: a nav_msgs/msg/Path; format=nav2: the goal "
                                     "of nav2's FollowWaypoints action (docs/commands.md)"}}}}}


@router.get("/api/plans/{plan_id}/sequence", response_model=CommandSequence, responses=_YAML)
def sequence(plan: PlanDep, db: DbSession, runner: Runner,
             format: Annotated[SequenceFormat, Query(description="json (the default), ros_path or nav2")] = "json",
             ) -> Response:
    """The plan's route at its current revision as rover commands: per leg a turn in place and a straight
    drive, each with its predicted poses, duration and checks. A plan with fewer than two waypoints: 422
    naming ``waypoints``.

    It is cut from the plan's simulation at that revision, the one ``…/simulation`` answers: ``X-Cache:
    hit`` when that was made before this request asked."""
    cached = "hit" if runner.simulation_made(plan) else "miss"
    made = plan_sequence(runner, db, plan)
    if format == "json":
        return Response(made.model_dump_json(), media_type="application/json", headers={"X-Cache": cached})
    write, media = EXPORTS[format]
    return Response(write(made), media_type=media, headers={
        "Content-Disposition": f'inline; filename="plan-{plan.id}-r{plan.revision}-{format}.yaml"',
        "X-Cache": cached})
