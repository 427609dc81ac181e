import pytest


@pytest.fixture(scope="session")
def postgres():
    """One throw-away PostgreSQL cluster for the whole run (each user gets its own database)."""
    from pg import Cluster

    cluster = Cluster()
    yield cluster
    cluster.stop()


@pytest.fixture(scope="module")
def admin(server):
    """An httpx client with the admin token of the module's ``server`` (each module defines its own)."""
    with server.client() as c:
        yield c

