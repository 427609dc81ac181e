"""Route repair: a safe, within-limits path between a plan's start and goal (docs/route.md)."""
from .repair import RepairResult, repair_route

__all__ = ["RepairResult", "repair_route"]
