import pytest

# The modules that take longest (docs/testing.md, "Measured times"), in that order. Under
# `pytest -n 2` (make test) each module is one unit of work for one worker (its module fixtures,
# e.g. its servers, are set up once), and the units are handed out in collection order: the long
# ones go first so that the two workers finish together instead of one waiting for the last long
# module. A module not listed runs after these, in the usual order.
SLOW_FIRST = [  # warm run of 24 December, 20:32 (two workers, machine otherwise idle): test time per module (s)
    "tests/test_jobs.py",                    # 105
    "tests/test_fuzz.py",                    # 85
    "tests/test_crash_durability.py",        # 70
    "tests/test_drive_job.py",               # 69
    "tests/test_no_lost_updates.py",         # 68
    "tests/test_first_minute.py",            # 63
    "tests/e2e/test_collaboration.py",       # 51
    "tests/test_preparation_jobs.py",        # 50
    "tests/e2e/test_planning_tools.py",      # 45
    "tests/test_hostile_rasters.py",         # 37
    "tests/e2e/test_map_editing.py",         # 35
    "tests/test_register.py",                # 32
    "tests/test_upload_memory.py",           # 29
    "tests/test_authz_matrix.py",            # 29
    "tests/test_tile_store.py",              # 29
    "tests/e2e/test_plan_view.py",           # 28
    "tests/e2e/test_playback_3d.py",         # 28
    "tests/e2e/test_drive_loop.py",          # 26
    "tests/e2e/test_relief.py",              # 26
    "tests/e2e/test_sizes.py",               # 26
    "tests/e2e/test_layout.py",              # 24
    "tests/e2e/test_scene3d_lod.py",         # 23
    "tests/e2e/test_upload.py",              # 23
    "tests/test_live.py",                    # 23
    "tests/e2e/test_mission_views.py",       # 22
    "tests/test_socket_revocation.py",       # 22
    "tests/test_authz_revocation.py",        # 22
    "tests/test_startup_race.py",            # 21
    "tests/test_security.py",                # 19
    "tests/test_request_gate.py",            # 19
    "tests/test_nginx_hostile.py",           # 18
    "tests/e2e/test_accounts_ui.py",         # 18
    "tests/test_slow_clients.py",            # 18
    "tests/e2e/test_login_and_plans.py",     # 17
    "tests/test_presence.py",                # 15
    "tests/test_client_address.py",          # 14
    "tests/e2e/test_accessibility.py",       # 13
    "tests/test_bad_uploads.py",             # 13
    "tests/test_synthetic.py",               # 12
    "tests/test_api.py",                     # 12
    "tests/e2e/test_approval.py",            # 12
    "tests/test_api_interchange.py",         # 11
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
