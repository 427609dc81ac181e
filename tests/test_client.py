"""wits.Client against a real server on loopback: typed results, revisions, roles, errors, live events."""
import numpy as np
import pytest

import wits
from wits.client import ConnectionFailed, Simulation
from wits.errors import AuthError, ConflictError, ForbiddenError, InputError, NotFoundError
from wits.plans.schema import Hazard, Plan
from wits.terrains.schema import TerrainOut

from server import free_port, shared_server

VIEWER_PASSWORD = "a viewer's long password"


@pytest.fixture(scope="module")
def server(request):
    return shared_server(request)


@pytest.fixture(scope="module")
def admin(server):
    with wits.Client(server.url, server.token) as c:
        yield c


@pytest.fixture(scope="module")
def terrain(admin):
    return admin.synthetic_terrain("client test", seed=5, size_m=40, cell_size=0.1)


@pytest.fixture
def plan(admin, terrain):
    return admin.create_plan("client drive", terrain.id, settings={"step": 0.1, "safe_distance": 1.0,
                                                                   "collision_distance": 0.3})


@pytest.fixture(scope="module")
def viewer(server, admin):
    admin.create_user("vera", VIEWER_PASSWORD, "viewer")
    with wits.Client(server.url, admin.issue_token("vera", "tests")) as c:
        yield c


def test_reads_are_typed_models(admin):
    assert admin.health()["status"] == "ok"
    assert admin.me().username == "admin" and admin.me().role == "admin"
    plans = admin.plans()
    assert plans and all(isinstance(p, Plan) for p in plans) and plans[0].name == "First drive"
    assert admin.plan(plans[0].id) == plans[0]
    assert [r.key for r in admin.rovers()] == wits.rovers.names()
    assert admin.rover("msl").wheel_radius == 0.25
    with pytest.raises(NotFoundError):
        admin.rover("nope")
    first = admin.terrain(plans[0].terrain_id)
    assert isinstance(first, TerrainOut) and first.kind == "synthetic"
    assert first.id in [t.id for t in admin.terrains()]


def test_a_plan_made_through_the_client_simulates_as_wits_does_in_process(admin, terrain, plan):
    assert plan.settings.step == 0.1
    r0 = plan.revision
    rock, rev = admin.add_hazard(plan.id, x=20, y=23.0, radius=0.8, comment="rock", revision=plan.revision)
    assert isinstance(rock, Hazard) and rock.comment == "rock" and rock.author == "admin" and rev == r0 + 1
    dune, rev = admin.add_hazard(plan.id, x=34, y=13, radius=1.0, comment="dune")  # adding needs no revision
    assert rev == r0 + 2 and [h.id for h in admin.hazards(plan.id)] == [rock.id, dune.id]
    route = [(5.0, 20.0), (35.0, 20.0), (35.0, 8.0)]
    change = admin.set_waypoints(plan.id, np.array(route), revision=rev)
    assert change.revision == r0 + 3 and admin.waypoints(plan.id).array().tolist() == [list(p) for p in route]

    sim = admin.simulation(plan.id)
    ground = wits.Terrain.synthetic(seed=5, size_m=40, cell_size=0.1)
    local = wits.simulate(ground, "m2020", route, [wits.Hazard(x=20, y=23.0, radius=0.8),
                                                   wits.Hazard(x=34, y=13, radius=1.0)], step=0.1)
    assert isinstance(sim, Simulation) and sim.revision == r0 + 3 and len(sim.samples) == len(local.samples.s)
    assert set(sim.samples) == set(local.samples)
    for name, expected in local.samples.items():
        got = sim.samples[name]
        assert got.shape == np.shape(expected), name
        if np.asarray(expected).dtype.kind == "f":
            assert got.dtype.kind == "f" and np.allclose(got, expected, rtol=0, atol=1e-6, equal_nan=True), name
        else:
            assert np.array_equal(got, expected), name
    assert sim.samples.wheel_z.shape == (len(local.samples.s), 6)
    assert {"safe", "risky"} <= set(sim.samples.hazard_class.tolist())
    assert sim.segments == local.segments and sim.violations == local.violations
    assert sim.summary == local.summary
    assert [(h.x, h.y, h.radius) for h in sim.hazards] == [(20, 23.0, 0.8), (34, 13, 1.0)]

    stateless = admin.simulate(terrain.id, route, admin.hazards(plan.id), step=0.1)
    assert stateless.revision is None and stateless.segments == sim.segments
    assert np.array_equal(stateless.samples.flags, sim.samples.flags)
    kinds = [f["properties"]["kind"] for f in admin.export_geojson(plan.id)["features"]]
    assert kinds.count("hazard") == 2 and kinds.count("waypoint") == 3 and "path" in kinds


def test_a_plan_without_a_route_has_an_empty_simulation_saying_why(admin, plan):
    sim = admin.simulation(plan.id)
    assert len(sim.samples) == 0 and sim.segments == [] and "two waypoints" in sim.message


def test_a_stale_revision_is_refused_with_the_current_one(admin, plan):
    admin.set_waypoints(plan.id, [(5, 5), (10, 10)], revision=plan.revision)
    with pytest.raises(ConflictError) as caught:
        admin.set_waypoints(plan.id, [(5, 5), (20, 20)], revision=plan.revision)
    assert caught.value.current_revision == plan.revision + 1 and caught.value.field == "revision"
    with pytest.raises(ConflictError):
        admin.update_plan(plan.id, name="renamed", revision=plan.revision)
    assert admin.waypoints(plan.id).waypoints[1].x == 10  # the refused write changed nothing
    renamed = admin.update_plan(plan.id, name="renamed", revision="latest")
    assert renamed.name == "renamed" and renamed.revision == plan.revision + 2
    with pytest.raises(InputError) as caught:
        admin.update_plan(plan.id, name="again", revision=None)
    assert caught.value.field == "revision"


def test_hazards_are_changed_and_deleted_on_their_revision(admin, plan):
    hazard, rev = admin.add_hazard(plan.id, x=10, y=10, radius=1.0, z=-3.5, comment="pit")
    changed, rev = admin.update_hazard(plan.id, hazard.id, radius=2.5, revision=rev)
    assert (changed.x, changed.y, changed.z, changed.radius, changed.comment) == (10, 10, -3.5, 2.5, "pit")
    moved, rev = admin.update_hazard(plan.id, hazard.id, x=12, revision=rev)
    ground = wits.Terrain.synthetic(seed=5, size_m=40, cell_size=0.1)
    assert moved.z == pytest.approx(ground.height_at(12, 10)) and moved.radius == 2.5  # moved: z follows the ground
    assert admin.delete_hazard(plan.id, hazard.id, revision=rev) == rev + 1
    with pytest.raises(NotFoundError):
        admin.hazard(plan.id, hazard.id)
    admin.delete_plan(plan.id, revision="latest")
    with pytest.raises(NotFoundError):
        admin.plan(plan.id)


def test_a_viewer_reads_but_cannot_write_unless_granted_a_role_on_the_plan(admin, viewer, plan):
    assert viewer.me().role == "viewer" and plan.id in [p.id for p in viewer.plans()]
    with pytest.raises(ForbiddenError):
        viewer.add_hazard(plan.id, x=10, y=10, radius=1)
    with pytest.raises(ForbiddenError):
        viewer.synthetic_terrain(seed=1, size_m=10, cell_size=0.1)
    admin.set_member(plan.id, "vera", "scientist")
    assert [(m.username, m.role) for m in admin.members(plan.id)] == [("vera", "scientist")]
    hazard, _ = viewer.add_hazard(plan.id, x=10, y=10, radius=1)
    assert hazard.author == "vera"
    admin.remove_member(plan.id, "vera")
    with pytest.raises(ForbiddenError):
        viewer.add_hazard(plan.id, x=11, y=10, radius=1)


def test_bad_input_names_its_field(admin, plan):
    cases = [
        (lambda: admin.add_hazard(plan.id, x=20, y=20, radius=-1), "radius"),
        (lambda: admin.add_hazard(plan.id, x=1e6, y=20, radius=1), "x"),
        (lambda: admin.set_waypoints(plan.id, [(5, 5), (900, 5)], revision=plan.revision), "waypoints[1]"),
        (lambda: admin.set_waypoints(plan.id, [(5, 5), (float("nan"), 5)], revision=plan.revision), "waypoints[1]"),
        (lambda: admin.create_plan("x", plan.terrain_id, rover="nope"), "rover"),
        (lambda: admin.update_plan(plan.id, settings={"safe_distance": 0.1, "collision_distance": 0.5},
                                   revision=plan.revision), "settings.safe_distance"),
        (lambda: admin.simulate(plan.terrain_id, [(5, 5)]), "waypoints"),
        (lambda: admin.upload_terrain("none", "/no/such/dem.tif"), "dem"),
    ]
    for call, field in cases:
        with pytest.raises(InputError) as caught:
            call()
        assert caught.value.field == field, (field, caught.value)
    assert admin.plan(plan.id).revision == plan.revision


def test_unknown_ids_and_bad_tokens(server, admin, plan):
    for call in (lambda: admin.plan(999_999), lambda: admin.hazard(plan.id, 999_999),
                 lambda: admin.terrain(999_999), lambda: admin.simulation(999_999)):
        with pytest.raises(NotFoundError):
            call()
    with wits.Client(server.url, "not-a-token") as stranger:
        with pytest.raises(AuthError):
            stranger.plans()
        with pytest.raises(AuthError):
            stranger.events(plan.id)
    with pytest.raises(NotFoundError):
        admin.events(999_999)


def test_tokens_are_made_listed_and_revoked(server, admin, viewer):
    with wits.Client.from_password(server.url, "vera", VIEWER_PASSWORD) as by_password:
        assert by_password.me().username == "vera"
        secret = by_password.create_token("cron job")
        token = next(t for t in by_password.tokens() if t.name == "cron job")
        with wits.Client(server.url, secret) as cron:
            assert cron.me().username == "vera"
            by_password.revoke_token(token.id)
            with pytest.raises(AuthError):
                cron.me()
    with pytest.raises(AuthError) as caught:
        wits.Client.from_password(server.url, "vera", "wrong password")
    assert caught.value.field == "password"


def test_events_bring_another_clients_change(server, admin, viewer, plan):
    admin.set_member(plan.id, "vera", "scientist")
    with admin.events(plan.id, timeout=5) as stream:
        hazard, rev = viewer.add_hazard(plan.id, x=15, y=15, radius=1.5, comment="seen live")
        event = next(stream)
        assert event.kind == "hazard_added" and event.author == "vera" and event.revision == rev
        assert event.plan_id == plan.id and event.payload["hazard"]["id"] == hazard.id
        with pytest.raises(TimeoutError):
            stream.timeout = 0.5
            next(stream)
    with admin.events(plan.id, after=event.event_id - 1, timeout=5) as replay:
        assert next(replay).event_id == event.event_id and replay.last_event_id == event.event_id


def test_uploads_a_dem_and_reads_its_heights_and_image(admin, tmp_path):
    import rasterio
    from rasterio.transform import from_origin

    z = (np.add.outer(np.arange(40.0), np.arange(60.0)) * 0.05).astype(np.float32)
    dem = tmp_path / "dem.tif"
    with rasterio.open(dem, "w", driver="GTiff", width=60, height=40, count=1, dtype="float32", crs="EPSG:32611",
                       transform=from_origin(500_000.0, 4_000_020.0, 0.5, 0.5)) as ds:
        ds.write(z, 1)
    uploaded = admin.upload_terrain("uploaded", dem)
    assert uploaded.kind == "upload" and uploaded.params["dem"] == "dem.tif"
    grid = admin.heights(uploaded.id, level=0)
    assert np.array_equal(grid.z, z) and grid.cell_size == (0.5, 0.5) and grid.origin == (500_000.0, 4_000_020.0)
    assert grid.terrain().height_at(500_000.25, 4_000_019.75) == pytest.approx(float(z[0, 0]))
    coarse = admin.heights(uploaded.id)
    assert coarse.level == coarse.levels - 1 and coarse.z.shape[0] <= 40
    assert admin.image(uploaded.id, max_size=32).startswith(b"\x89PNG\r\n\x1a\n")
    text = tmp_path / "notes.tif"
    text.write_text("not a raster")
    with pytest.raises(wits.WitsError) as caught:
        admin.upload_terrain("bad", text)
    assert isinstance(caught.value, (InputError, wits.TerrainError)) and caught.value.status == 422


def test_a_server_that_is_not_running_is_a_connection_error():
    with wits.Client(f"http://127.0.0.1:{free_port()}", "token", timeout=5) as nobody:
        with pytest.raises(ConnectionFailed) as caught:
            nobody.plans()
        assert "127.0.0.1" in str(caught.value)
        with pytest.raises(ConnectionFailed):
            nobody.events(1)
    assert issubclass(ConnectionFailed, wits.WitsError)


def test_plan_files_export_and_import(admin, plan, tmp_path):
    from wits.errors import ImportRowsError

    _, rev = admin.add_hazard(plan.id, x=20, y=20, radius=1.5, comment="crater rim")
    rev = admin.set_waypoints(plan.id, [(5, 5), (35, 5)], revision=rev).revision
    assert admin.export_file(plan.id, "hazards.csv").decode().splitlines()[0] == "x,y,z,radius,comment,source"
    poses = tmp_path / "poses.csv"
    admin.export_file(plan.id, "poses.csv", to=poses)
    assert len(poses.read_text().splitlines()) == 1 + len(admin.simulation(plan.id).samples)

    copy = admin.import_plan(admin.export_file(plan.id, "plan.json"))
    assert copy.id != plan.id and copy.terrain_id == plan.terrain_id
    assert [(h.x, h.y, h.radius, h.comment) for h in admin.hazards(copy.id)] == [(20, 20, 1.5, "crater rim")]
    assert admin.waypoints(copy.id).array().tolist() == [[5, 5], [35, 5]]

    rocks = tmp_path / "rocks.csv"
    rocks.write_text("x,y,radius,comment\n10,10,0.5,a\n12,10,0.7,b\n")
    done = admin.import_hazards(plan.id, rocks, revision=rev)
    assert done.count == 2 and done.revision == rev + 1 and len(admin.hazards(plan.id)) == 3
    route = b'{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},\n' \
            b' "geometry": {"type": "LineString", "coordinates": [[5, 30], [20, 30], [35, 30]]}}]}'
    done = admin.import_waypoints(plan.id, route, filename="route.geojson", revision=done.revision)
    assert done.count == 3 and admin.waypoints(plan.id).array().tolist() == [[5, 30], [20, 30], [35, 30]]
    with pytest.raises(ConflictError):
        admin.import_waypoints(plan.id, route, filename="route.geojson", revision=rev)

    bad = tmp_path / "bad.csv"
    bad.write_text("x,y,radius\n10,10,1\n10,10,-2\n900,10,1\n")
    with pytest.raises(ImportRowsError) as caught:
        admin.import_hazards(plan.id, bad)
    assert [(r["line"], r.get("field")) for r in caught.value.rows] == [(3, "radius"), (4, "x")]
    assert len(admin.hazards(plan.id)) == 3  # nothing of the bad file was imported
    with pytest.raises(InputError) as caught:
        admin.export_file(plan.id, "plan.xml")
    assert caught.value.field == "name"


def test_the_client_imports_no_server_code():
    import subprocess
    import sys

    code = ("import sys, wits; wits.Client; import wits.client; "
            "print(sorted({m.split('.')[0] for m in sys.modules} & {'fastapi', 'starlette', 'sqlalchemy', 'uvicorn'}))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0 and run.stdout.strip() == "[]", run.stderr


def test_a_taken_user_name_raises_already_exists(admin, viewer):
    from wits.errors import AlreadyExistsError

    with pytest.raises(AlreadyExistsError) as caught:
        admin.create_user("vera", "a different password", "planner")
    assert (caught.value.status, caught.value.code, caught.value.field) == (409, "exists", "username")
    assert not isinstance(caught.value, ConflictError)  # no revision to retry with
