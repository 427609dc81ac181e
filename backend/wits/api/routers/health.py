from fastapi import APIRouter

from ...version import __version__

router = APIRouter(tags=["health"])


@router.get("/api/health")
def health() -> dict:
    """Liveness; the only endpoint that needs no authentication."""
    return {"status": "ok", "version": __version__}
