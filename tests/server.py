"""A real wits server in a child process on a free loopback port, with its own data directory."""
from __future__ import annotations

import os
import socket
import subprocess
import sys
import time

import httpx


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    def __init__(self, data_dir, token: str = "test-admin-token", database_url: str | None = None, **extra_env):
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.token = token
        self.data_dir = data_dir
        self.database_url = database_url
        env = {**os.environ, "WITS_DATA_DIR": str(data_dir), "WITS_BOOTSTRAP_TOKEN": token,
               "WITS_HOST": "127.0.0.1", "WITS_PORT": str(self.port)}
        if database_url:
            env["WITS_DATABASE_URL"] = database_url
        env.update(extra_env)
        self.log = open(os.path.join(str(data_dir), "server.log"), "w")
        self.proc = subprocess.Popen([sys.executable, "-m", "wits.cli", "serve"], env=env, stdout=self.log,
                                     stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited: {open(self.log.name).read()}")
            try:
                if httpx.get(self.url + "/api/health", timeout=1).status_code == 200:
                    return
            except httpx.HTTPError:
                time.sleep(0.2)
        self.stop()
        raise RuntimeError("server did not start within 60 s")

    def client(self, token: str | None = "admin") -> httpx.Client:
        headers = {}
        if token == "admin":
            token = self.token
        if token:
            headers["Authorization"] = f"Bearer {token}"
        return httpx.Client(base_url=self.url, headers=headers, timeout=60)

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
