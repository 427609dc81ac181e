import pytest

# The modules that take longest (docs/testing.md, "Measured times"), in that order but for the browser
# modules, which run as one block. Under `pytest -n 2` (make test) each module is one unit of work for one
# worker (its module fixtures, e.g. its servers, are set up once), and the units are handed out in
# collection order: the long ones go first so that the two workers finish together instead of one
# waiting for the last long module. A module not listed runs after these, in the usual order.
SLOW_FIRST = [  # warm run of 25 December, 04:36 (two workers, machine otherwise idle): test time per module (s)
    "tests/test_fuzz.py",                    # 145
    "tests/test_jobs.py",                    # 129
    "tests/test_drive_job.py",               # 64
    "tests/test_crash_durability.py",        # 60
    "tests/test_no_lost_updates.py",         # 52
    "tests/test_preparation_jobs.py",        # 51
    "tests/test_first_minute.py",            # 49
    # Every browser module, one after another: a worker's browser modules in a row share one Chromium
    # (tests/e2e/conftest.py), started again after any other module.
    "tests/e2e/test_collaboration.py",       # 62
    "tests/e2e/test_planning_tools.py",      # 39
    "tests/e2e/test_playback_3d.py",         # 30
    "tests/e2e/test_sizes.py",               # 30
    "tests/e2e/test_plan_view.py",           # 28
    "tests/e2e/test_layout.py",              # 27
    "tests/e2e/test_map_editing.py",         # 25
    "tests/e2e/test_scene3d_lod.py",         # 22
    "tests/e2e/test_upload.py",              # 20
    "tests/e2e/test_drive_loop.py",          # 20
    "tests/e2e/test_relief.py",              # 19
    "tests/e2e/test_mission_views.py",       # 18
    "tests/e2e/test_approval.py",            # 15
    "tests/e2e/test_login_and_plans.py",     # 15
    "tests/e2e/test_accessibility.py",       # 11
    "tests/e2e/test_csp.py",                 # 11
    "tests/e2e/test_closeup.py",             # 10
    "tests/e2e/test_keyboard.py",            # 10
    "tests/e2e/test_accounts_ui.py",         # 9
    "tests/e2e/test_overhead_native.py",     # 9
    "tests/test_hostile_rasters.py",         # 34
    "tests/test_register.py",                # 28
    "tests/test_upload_memory.py",           # 26
    "tests/test_tile_store.py",              # 22
    "tests/test_request_gate.py",            # 19
    "tests/test_startup_race.py",            # 17
    "tests/test_slow_clients.py",            # 16
    "tests/test_nginx_hostile.py",           # 15
    "tests/test_security.py",                # 14
    "tests/test_bad_uploads.py",             # 13
    "tests/test_client_address.py",          # 13
    "tests/test_authz_matrix.py",            # 13
    "tests/test_synthetic.py",               # 11
    "tests/test_api_interchange.py",         # 10
    "tests/test_live.py",                    # 9
    "tests/test_api.py",                     # 6
]


def _module(item) -> str:
    return item.nodeid.split("::", 1)[0]


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Long modules first (stable: within a module, and among the others, the order is unchanged).

    ``--dist loadfile`` keeps each module on one worker. Not ``loadgroup`` with an ``xdist_group``
    mark per module: pytest-xdist 3.8 names the group by rewriting ``item._nodeid``, which pytest 9
    no longer reads, so every module was split over both workers and its module fixtures (its
    servers) were set up twice (tests/test_scheduling.py)."""
    rank = {name: i for i, name in enumerate(SLOW_FIRST)}
    items.sort(key=lambda item: rank.get(_module(item), len(rank)))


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
