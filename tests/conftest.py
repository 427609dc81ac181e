import pytest

# The modules that take longest (docs/testing.md, measured from the junit times), in that order. Under
# `pytest -n 2` (make test) each module is one unit of work for one worker (its module fixtures,
# e.g. its servers, are set up once), and the units are handed out in collection order: the long
# ones go first so that the two workers finish together instead of one waiting for the last long
# module. A module not listed runs after these, in the usual order.
SLOW_FIRST = [
    "tests/test_fuzz.py",
    "tests/e2e/test_scene3d_lod.py",
    "tests/test_no_lost_updates.py",
    "tests/test_crash_durability.py",
    "tests/e2e/test_overhead_native.py",
    "tests/test_upload_memory.py",
    "tests/test_bad_uploads.py",
    "tests/e2e/test_playback_3d.py",
    "tests/e2e/test_plan_view.py",
    "tests/e2e/test_map_editing.py",
    "tests/e2e/test_planning_tools.py",
    "tests/e2e/test_upload.py",
    "tests/e2e/test_csp.py",
    "tests/e2e/test_login_and_plans.py",
    "tests/test_api.py",
    "tests/test_authz_matrix.py",
    "tests/test_nginx_tiles.py",
    "tests/test_s3.py",
]


def _module(item) -> str:
    return item.nodeid.split("::", 1)[0]


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Long modules first (stable: within a module, and among the others, the order is unchanged), and
    each module its own xdist group, so that ``--dist loadgroup`` keeps a module on one worker."""
    rank = {name: i for i, name in enumerate(SLOW_FIRST)}
    items.sort(key=lambda item: rank.get(_module(item), len(rank)))
    if config.pluginmanager.hasplugin("xdist"):
        for item in items:
            item.add_marker(pytest.mark.xdist_group(_module(item)))


@pytest.fixture(scope="session")
def postgres():
    """One throw-away PostgreSQL cluster for the whole run (each user gets its own database); under
    xdist one per worker."""
    from pg import Cluster

    cluster = Cluster()
    cluster.before_stop = []  # e.g. the shared PostgreSQL server (server.shared_server): stopped first
    yield cluster
    try:
        for stop in cluster.before_stop:
            stop()
    finally:
        cluster.stop()


@pytest.fixture(scope="session")
def shared_servers():
    """The servers of :func:`server.shared_server`, by database: one each per session (per xdist worker)."""
    servers = {}
    yield servers
    for s in servers.values():
        s.stop()


@pytest.fixture(scope="module")
def admin(server):
    """An httpx client with the admin token of the module's ``server`` (each module defines its own)."""
    with server.client() as c:
        yield c
