from fastapi import APIRouter
from pydantic import BaseModel

from ... import __version__

router = APIRouter(tags=["health"])


class Health(BaseModel):
    status: str
    version: str


@router.get("/api/health")
def health() -> Health:
    """Liveness; the only endpoint that needs no authentication."""
    return Health(status="ok", version=__version__)
