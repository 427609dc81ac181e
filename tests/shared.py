"""The real test files (tests/data: the Gale crater DEM and orthoimage, the same DEM as PDS3 / ISIS3 /
PDS4, ISIS3 fixtures; see the NOTICE files there), so that a clone tests everything.

The app itself never needs them; a test that names a file which is not there fails, it never skips.
"""
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent / "data"
GALE = DATA / "gale"
FORMATS = DATA / "formats"


def need(path: Path) -> Path:
    """``path``, or a failed test naming the missing file."""
    if not Path(path).exists():
        pytest.fail(f"test data missing: {path} (tests/data is part of the repository)")
    return Path(path)
