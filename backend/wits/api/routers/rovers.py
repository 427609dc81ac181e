from fastapi import APIRouter

from ... import rovers
from ...errors import NotFoundError
from ...rover.geometry import RoverGeometry
from ..deps import Viewer

router = APIRouter(prefix="/api/rovers", tags=["rovers"])


@router.get("")
def list_rovers(_user: Viewer) -> list[RoverGeometry]:
    return [rovers.get(k) for k in rovers.names()]


@router.get("/{key}")
def get_rover(key: str, _user: Viewer) -> RoverGeometry:
    """A preset's geometry; an unknown key is a 404 (in a plan or a simulation, the same name is a 422)."""
    if key not in rovers.names():
        raise NotFoundError(f"no rover preset {key!r}; presets: {', '.join(rovers.names())}", field="key")
    return rovers.get(key)
