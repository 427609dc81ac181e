from typing import Literal

from fastapi import APIRouter
from fastapi.responses import JSONResponse
from pydantic import BaseModel

from ... import __version__
from ..deps import Starting

router = APIRouter(tags=["health"])


class Health(BaseModel):
    status: Literal["ok", "starting"]
    version: str


@router.get("/api/health", responses={503: {"model": Health, "description": "still starting: the solvers are "
                                            "being loaded; try again after Retry-After seconds"}})
def health(startup: Starting) -> Health:
    """Liveness and readiness; the only endpoint that needs no authentication. ``starting`` (503) until the
    solvers are loaded, then ``ok``."""
    if not startup.ready:
        return JSONResponse(Health(status="starting", version=__version__).model_dump(), status_code=503,
                            headers={"Retry-After": "1"})
    return Health(status="ok", version=__version__)
