"""A real wits server in a child process on a free loopback port, with its own data directory."""
from __future__ import annotations

import glob
import os
import socket
import subprocess
import time

import httpx

import forkserver

# httpx builds an SSL context from certifi's bundle for every Client and every httpx.get (~20 ms of CPU
# each), even for the http:// loopback servers here: a server start's health polls alone were half a
# second of the worker's CPU. One context, made once, serves every client a test makes.
TLS = httpx.create_ssl_context()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def listening_inodes(port: int) -> set[str]:
    """The socket inodes listening on 127.0.0.1:``port`` (from /proc/net/tcp)."""
    wanted = f"0100007F:{port:04X}"
    found = set()
    with open("/proc/net/tcp") as f:
        for line in f.readlines()[1:]:
            fields = line.split()
            if fields[1] == wanted and fields[3] == "0A":  # local address, state LISTEN
                found.add(fields[9])
    return found


def listens(pid: int, port: int) -> bool:
    """Whether process ``pid`` itself holds the listening socket on ``port`` (not some other server
    that took the port between :func:`free_port` and our child's bind, e.g. one of another pytest worker)."""
    inodes = {f"socket:[{i}]" for i in listening_inodes(port)}
    for fd in glob.glob(f"/proc/{pid}/fd/*"):
        try:
            if os.readlink(fd) in inodes:
                return True
        except OSError:
            pass
    return False


class Server:
    """``python -m wits.cli serve`` on a free port. ``Server(...)`` returns once it answers
    /api/health; ``Server(..., wait=False)`` returns at once (start several, then :meth:`wait` each:
    they then start concurrently)."""

    ATTEMPTS = 4  # a port taken between free_port() and the bind: another port, a new child

    def __init__(self, data_dir, token: str = "test-admin-token", database_url: str | None = None, wait: bool = True,
                 log_name: str = "server.log", **extra_env):
        self.token = token
        self.data_dir = data_dir
        self.database_url = database_url
        self.extra_env = extra_env
        self.log = open(os.path.join(str(data_dir), log_name), "a")
        self.attempt = 0
        self._spawn()
        if wait:
            self.wait()

    def _spawn(self) -> None:
        self.attempt += 1
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        env = {**os.environ, "WITS_DATA_DIR": str(self.data_dir), "WITS_BOOTSTRAP_TOKEN": self.token,
               "WITS_HOST": "127.0.0.1", "WITS_PORT": str(self.port)}
        if self.database_url:
            env["WITS_DATABASE_URL"] = self.database_url
        env.update(self.extra_env)
        self.log_start = self.log.tell()
        self.proc = forkserver.start(["serve"], env, self.log)

    def _output(self) -> str:
        self.log.flush()
        with open(self.log.name) as f:
            f.seek(self.log_start)
            return f.read()

    def wait(self, timeout: float = 300) -> "Server":
        """Until the child answers /api/health ``ok`` on its port (and is the one listening there). It says
        ``starting`` (503) until its solvers are loaded: a second from numba's cache, a minute or two of
        compiling on a cold one (a module run alone in a fresh clone), hence the long bound."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                out = self._output()
                if "address already in use" in out.lower() and self.attempt < self.ATTEMPTS:
                    self._spawn()
                    continue
                self.log.close()
                raise RuntimeError(f"server exited: {out}")
            try:
                if httpx.get(self.url + "/api/health", timeout=1, verify=TLS).status_code == 200:
                    if listens(self.proc.pid, self.port):
                        return self
                    # Someone else answers on our port: ours will fail to bind (and exit) or is about to.
                    if self.attempt < self.ATTEMPTS:
                        self._kill()
                        self._spawn()
                        continue
                    raise RuntimeError(f"another process listens on port {self.port}")
            except httpx.HTTPError:
                pass
            time.sleep(0.1)
        self.stop()
        raise RuntimeError(f"server did not start within {timeout:.0f} s: {self._output()}")

    def _kill(self) -> None:
        self.proc.kill()
        self.proc.wait()

    def client(self, token: str | None = "admin") -> httpx.Client:
        headers = {}
        if token == "admin":
            token = self.token
        if token:
            headers["Authorization"] = f"Bearer {token}"
        return httpx.Client(base_url=self.url, headers=headers, timeout=60, verify=TLS)

    def stop(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            raise RuntimeError("the server did not stop within 15 s of SIGTERM") from None
        finally:
            self.log.close()


def serve(request, tmp_path_factory, name: str):
    """A :class:`server.Server` for a module fixture, on SQLite or, when the fixture is parametrized
    with ``"postgresql"``, on a fresh database of the session's throw-away cluster; stopped after."""
    database = getattr(request, "param", "sqlite")
    url = request.getfixturevalue("postgres").new_database() if database == "postgresql" else None
    s = Server(tmp_path_factory.mktemp(name), database_url=url)
    yield s
    s.stop()


def server_pair(request):
    """Two servers for a module fixture parametrized ``"sqlite"`` / ``"postgresql: two processes"``: on
    SQLite the worker's shared server twice, on PostgreSQL the worker's :func:`shared_pair` (what one
    changes, the other must hear of)."""
    if request.param == "sqlite":
        return [shared_server(request, "sqlite")] * 2
    return shared_pair(request, "postgresql")


def shared_pair(request, database: str | None = None) -> list[Server]:
    """Two server processes on one database and one data directory: the worker's :func:`shared_server`
    on ``database`` and a second process beside it, started on first use and kept for the session (so a
    module of two processes starts none of its own). The same rules as the shared server's: make your
    own plans and users, never assume an empty server. The second process runs no jobs
    (``WITS_JOB_RUNNER=0``): the modules after one that used the pair find the shared server as it was,
    the one process that runs their jobs and holds their results in its caches."""
    database = database or getattr(request, "param", "sqlite")
    first = shared_server(request, database)
    servers = request.getfixturevalue("shared_servers")
    key = f"{database}: second process"
    if key not in servers:
        servers[key] = Server(first.data_dir, token=first.token, database_url=first.database_url,
                              log_name="second-server.log", WITS_JOB_RUNNER="0")
        if database == "postgresql":
            request.getfixturevalue("postgres").before_stop.insert(0, lambda: servers.pop(key).stop())
    return [first, servers[key]]


def shared_server(request, database: str | None = None) -> Server:
    """The server this worker's modules share on ``database`` (``"sqlite"`` or ``"postgresql"``; by
    default the fixture's ``request.param``, else sqlite), started on first use, stopped at the end of
    the session. Modules on it never assume an empty server: they make their own plans, terrains and
    users (with names of their own) and find them by id or name; the plan and terrain a fresh server
    makes ("First drive", terrain 1) are there and are only read. A module that needs other settings,
    its own data directory, a restart or a kill, or that lists or deletes what others made, takes a
    :func:`serve` or a :class:`Server` of its own."""
    database = database or getattr(request, "param", "sqlite")
    servers = request.getfixturevalue("shared_servers")
    if database not in servers:
        url = None
        if database == "postgresql":
            cluster = request.getfixturevalue("postgres")
            url = cluster.new_database()
        data = request.getfixturevalue("tmp_path_factory").mktemp(f"shared-{database}")
        servers[database] = Server(data, database_url=url)
        if database == "postgresql":  # stopped before the cluster is, whichever session fixture ends first
            cluster.before_stop.append(lambda: servers.pop("postgresql").stop())
    return servers[database]


def user_on(client: httpx.Client, name: str, role: str, password: str) -> None:
    """Make the user ``name`` with ``role`` through the admin ``client``, or, where an earlier module on
    the same shared server made it, check it has that role: two modules that give one name two roles
    would otherwise each see the other's user (a 409 taken for "already mine")."""
    r = client.post("/api/users", json={"username": name, "password": password, "role": role})
    if r.status_code == 409:
        existing = client.get(f"/api/users/{name}").json()["role"]
        assert existing == role, f"user {name!r} is {existing} on this shared server, asked for {role}: rename one"
        return
    assert r.status_code == 201, r.text


def upload_ready(client: httpx.Client, name: str, files: dict, timeout: float = 300) -> dict:
    """Upload ``files`` (form field -> path) as a terrain named ``name`` and wait until it is prepared."""
    handles = {field: (path.name, open(path, "rb"), "image/tiff") for field, path in files.items()}
    try:
        r = client.post("/api/terrains", data={"name": name}, files=handles, timeout=timeout)
    finally:
        for _, f, _ in handles.values():
            f.close()
    assert r.status_code == 201, r.text
    terrain = r.json()
    deadline = time.monotonic() + timeout
    while terrain["status"] == "preparing" and time.monotonic() < deadline:
        time.sleep(0.2)
        terrain = client.get(f"/api/terrains/{terrain['id']}").json()
    assert terrain["status"] == "ready", terrain
    return terrain


def shared_plan_fixtures(terrain_name: str, seed: int, cell_size: float = 0.1):
    """The fixtures of a module that works on plans on both shared servers: ``server`` (SQLite, then
    PostgreSQL), ``admin`` (an httpx client) and ``terrain`` (a 40 m synthetic terrain of the module's
    own name, ``cell_size`` metres). Use as ``server, admin, terrain = shared_plan_fixtures("mine.terrain", 5)``."""
    import pytest

    @pytest.fixture(scope="module", params=["sqlite", "postgresql"])
    def server(request):
        return shared_server(request)

    @pytest.fixture(scope="module")
    def admin(server):
        with server.client() as c:
            yield c

    @pytest.fixture(scope="module")
    def terrain(admin):
        return admin.post("/api/terrains/synthetic", json={"name": terrain_name, "seed": seed, "size_m": 40,
                                                           "cell_size": cell_size}).json()

    return server, admin, terrain


def poll(client: httpx.Client, path: str, done, timeout: float = 180.0):
    """``GET path``'s JSON once ``done(answer)`` holds (every 0.2 s), or its last answer after ``timeout``."""
    deadline = time.monotonic() + timeout
    while True:
        answer = client.get(path).json()
        if done(answer) or time.monotonic() > deadline:
            return answer
        time.sleep(0.2)


def worker(env: dict):
    """A `wits worker` process with ``env`` (its output dropped): one of docker-compose's job runners."""
    with open(os.devnull, "w") as out:
        return forkserver.start(["worker"], env, out)
