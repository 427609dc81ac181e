"""wits.Client's plan tools against a real server: hazard detection and route repair (nothing stored)."""
import numpy as np
import pytest

import wits
from wits.errors import ForbiddenError, InputError

from server import shared_server


@pytest.fixture(scope="module")
def server(request):
    return shared_server(request)


@pytest.fixture(scope="module")
def admin(server):
    with wits.Client(server.url, server.token) as c:
        yield c


@pytest.fixture(scope="module")
def viewer(server, admin):
    admin.create_user("vic", "a viewer's long password", "viewer")
    with wits.Client(server.url, admin.issue_token("vic")) as c:
        yield c


@pytest.fixture
def plan(admin):
    terrain = admin.synthetic_terrain("tools", seed=5, size_m=40, cell_size=0.1)
    return admin.create_plan("tools", terrain.id, settings={"step": 0.1})


def test_detection_suggests_hazards_without_storing_them(admin, viewer, plan):
    found = admin.detect(plan.id)
    assert found.thresholds["slope_deg"] == wits.rovers.get("m2020").limits.tilt_deg
    assert all(s.kind in ("rock", "step", "slope", "rough") and s.radius > 0 for s in found.suggestions)
    assert admin.hazards(plan.id) == [] and admin.plan(plan.id).revision == plan.revision
    strict = admin.detect(plan.id, slope_deg=5.0, region=[0, 0, 20, 20])
    assert all(0 <= s.x <= 20 + s.radius and 0 <= s.y <= 20 + s.radius for s in strict.suggestions)
    with pytest.raises(InputError) as caught:
        admin.detect(plan.id, slope_deg=95)
    assert caught.value.field == "slope_deg"
    with pytest.raises(ForbiddenError):
        viewer.detect(plan.id)


def test_route_repair_proposes_a_safe_path_that_is_accepted_on_its_revision(admin, viewer, tmp_path):
    import rasterio
    from rasterio.transform import from_origin

    dem = tmp_path / "flat.tif"
    with rasterio.open(dem, "w", driver="GTiff", width=60, height=40, count=1, dtype="float32", crs="EPSG:32611",
                       transform=from_origin(500_000.0, 4_000_020.0, 0.5, 0.5)) as ds:
        ds.write(np.zeros((40, 60), dtype=np.float32), 1)
    flat = admin.upload_terrain("flat", dem)
    plan = admin.create_plan("blocked", flat.id, settings={"step": 0.1})
    start, goal = (500_005.0, 4_000_010.0), (500_025.0, 4_000_010.0)
    _, rev = admin.add_hazard(plan.id, x=500_015.0, y=4_000_010.0, radius=2.0, comment="boulder")
    rev = admin.set_waypoints(plan.id, [start, goal], revision=rev).revision
    assert admin.simulation(plan.id).summary["worst_class"] == "collision"
    proposal = admin.repair(plan.id)
    assert proposal.ok and proposal.revision == rev and proposal.blocked_at is None
    assert (proposal.waypoints[0].x, proposal.waypoints[0].y) == start
    assert (proposal.waypoints[-1].x, proposal.waypoints[-1].y) == goal
    assert proposal.length_m > proposal.original_length_m == pytest.approx(20.0)
    assert admin.plan(plan.id).revision == rev  # a proposal changes nothing
    admin.set_waypoints(plan.id, proposal.waypoints, revision=proposal.revision)
    assert admin.simulation(plan.id).summary["worst_class"] == "safe"
    with pytest.raises(ForbiddenError):
        viewer.repair(plan.id)
