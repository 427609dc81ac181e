"""Debian's nginx running deploy/nginx/wits.conf.template on loopback, in front of a test server
(tests/test_nginx_tiles.py, tests/test_nginx_hostile.py). nginx missing: skipped, or failed under CI."""
import os
import shutil
import subprocess
import time
from pathlib import Path

import httpx
import pytest

from server import TLS, free_port

ROOT = Path(__file__).resolve().parents[1]
TEMPLATE = ROOT / "deploy" / "nginx" / "wits.conf.template"


def nginx_binary() -> str:
    found = shutil.which("nginx") or next((p for p in ("/usr/sbin/nginx",) if os.access(p, os.X_OK)), None)
    if found is None:
        message = "nginx is not installed (apt-get install nginx)"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    return found


def render(upstream_port: int, listen_port: int, cache_dir: Path, max_upload_mb: int = 2048) -> str:
    """The template as the nginx image would run it (``${WITS_MAX_UPLOAD_MB}`` substituted, nginx's own
    ``$variables`` left alone), with Docker's names swapped for loopback ones: the upstream is the test
    server (no ``resolve``: Debian's nginx 1.22 lacks it, and no resolver is needed), the listen port a
    free one, the cache directory a temporary one."""
    conf = TEMPLATE.read_text()
    swaps = {"${WITS_MAX_UPLOAD_MB}": str(max_upload_mb),
             "resolver 127.0.0.11 valid=10s ipv6=off;": "",
             "server wits:8000 resolve;": f"server 127.0.0.1:{upstream_port};",
             "listen 80;": f"listen 127.0.0.1:{listen_port};",
             "/var/cache/nginx/wits-tiles": str(cache_dir)}
    for old, new in swaps.items():
        assert old in conf, old
        conf = conf.replace(old, new)
    assert "${" not in conf
    return conf


class Nginx:
    def __init__(self, folder: Path, upstream_port: int):
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.folder = folder
        self.cache = folder / "cache"
        (folder / "wits.conf").write_text(render(upstream_port, self.port, self.cache))
        temp = "\n".join(f"    {kind}_temp_path {folder / kind};" for kind in
                         ("client_body", "proxy", "fastcgi", "uwsgi", "scgi"))
        # As root, the workers run as root too: pytest's temporary folders are private to their owner.
        user = "user root;\n" if os.geteuid() == 0 else ""
        (folder / "nginx.conf").write_text(
            f"{user}daemon off;\nworker_processes 1;\npid {folder / 'nginx.pid'};\nerror_log {folder / 'error.log'} info;\n"
            f"events {{ worker_connections 256; }}\n"
            f"http {{\n    access_log {folder / 'access.log'};\n{temp}\n    include {folder / 'wits.conf'};\n}}\n")
        binary = nginx_binary()
        args = [binary, "-p", str(folder), "-e", str(folder / "error.log"), "-c", str(folder / "nginx.conf")]
        check = subprocess.run([*args, "-t"], capture_output=True, text=True)
        assert check.returncode == 0, check.stderr
        self.proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            assert self.proc.poll() is None, (folder / "error.log").read_text()
            try:
                httpx.get(self.url + "/api/health", timeout=1, verify=TLS)
                return
            except httpx.HTTPError:
                time.sleep(0.1)
        self.stop()
        raise RuntimeError("nginx did not start within 20 s")

    def stop(self):
        self.proc.terminate()  # SIGTERM: fast shutdown of the master and its workers
        try:
            self.proc.wait(15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()

    def cached_files(self) -> list[Path]:
        return [p for p in self.cache.rglob("*") if p.is_file()]


def proxied_server(tmp_path_factory, name: str, **server_env):
    """A module fixture's (server, nginx in front of it), each in a folder of its own; stopped after."""
    from server import Server

    nginx_binary()
    server = Server(tmp_path_factory.mktemp(f"{name}-app"), **server_env)
    try:
        proxy = Nginx(tmp_path_factory.mktemp(f"{name}-proxy"), server.port)
        try:
            yield server, proxy
        finally:
            proxy.stop()
    finally:
        server.stop()
