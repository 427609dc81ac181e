"""The Python client of a wits server: ``wits.Client(url, token)`` (see docs/scripting.md).

It speaks only HTTP and WebSocket (httpx, websockets): no FastAPI, no database.
"""
from ..errors import ConnectionFailed, ServerError
from .core import Client
from .events import EventStream
from .models import (Detection, Event, HazardWrite, HeightGrid, Member, PlanState, Proposal, Simulation, Suggestion,
                     Token, User, Waypoints)

__all__ = ["Client", "ConnectionFailed", "ServerError", "EventStream", "Event", "HazardWrite", "HeightGrid",
           "Member", "PlanState", "Simulation", "Token", "User", "Waypoints", "Detection", "Suggestion", "Proposal"]
