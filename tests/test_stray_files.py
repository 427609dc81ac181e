"""wits writes nothing outside its data and cache directories (issue 23: a debug log went to a
predictable name in /tmp, a world-writable folder).

Every file a server or worker process opens for writing is seen through a Python audit hook (PEP 578,
installed by a ``sitecustomize`` on the child's path), while the processes do a day's work: log in,
create a plan and a terrain, edit, simulate, import and export, fetch tiles, run a job.
"""
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from server import Server

HOOK = textwrap.dedent("""
    import os, sys
    _log = os.open(os.environ["WITS_TEST_WRITES_LOG"], os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
    _WRITE = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_APPEND | os.O_TRUNC

    def _hook(event, args):
        if event != "open" or not isinstance(args[0], (str, bytes, os.PathLike)):
            return
        path, mode, flags = args
        writes = (mode is not None and any(c in mode for c in "wax+")) or (mode is None and flags & _WRITE)
        if writes:
            os.write(_log, (os.path.abspath(os.fsdecode(path)) + "\\n").encode())

    sys.addaudithook(_hook)
""")


def allowed(path: str, roots) -> bool:
    # Compiled code: Python's bytecode and numba's kernels, beside the sources (as every Python program).
    return "/__pycache__" in path or path == os.devnull or any(path.startswith(str(r) + os.sep) for r in roots)


def test_the_server_and_a_worker_write_only_in_their_data_and_cache_directories(tmp_path):
    hook_dir, data, cache, temp = (tmp_path / n for n in ("hook", "data", "cache", "temp"))
    for folder in (hook_dir, data, cache, temp):
        folder.mkdir()
    (hook_dir / "sitecustomize.py").write_text(HOOK)
    log = tmp_path / "writes.log"
    env = {"PYTHONPATH": os.pathsep.join([str(hook_dir), os.environ.get("PYTHONPATH", "")]),
           "WITS_TEST_WRITES_LOG": str(log), "WITS_CACHE_DIR": str(cache), "TMPDIR": str(temp)}
    server = Server(data, **env)
    try:
        with server.client() as admin:
            terrain = admin.post("/api/terrains/synthetic", json={"seed": 3, "size_m": 30, "cell_size": 0.25})
            assert terrain.status_code == 201, terrain.text
            tid = terrain.json()["id"]
            deadline = time.monotonic() + 120
            while admin.get(f"/api/terrains/{tid}").json().get("status") not in ("ready", None):
                assert time.monotonic() < deadline, "the terrain was not prepared within 120 s"
                time.sleep(0.2)
            plan = admin.post("/api/plans", json={"name": "a day", "terrain_id": tid}).json()
            pid = plan["id"]
            assert admin.post(f"/api/plans/{pid}/hazards", json={"x": 10, "y": 10, "radius": 1,
                                                                 "comment": "rock"}).status_code == 201
            r = admin.put(f"/api/plans/{pid}/waypoints/import", headers={"If-Match": '"2"'},
                          files={"file": ("w.csv", b"x,y\n2,2\n20,25\n", "text/csv")})
            assert r.status_code == 200, r.text
            assert admin.get(f"/api/plans/{pid}/simulation").status_code == 200
            for name in ("plan.json", "hazards.csv", "poses.csv"):
                assert admin.get(f"/api/plans/{pid}/export/{name}").status_code == 200
            assert admin.get(f"/api/terrains/{tid}/image").status_code == 200
            r = admin.post(f"/api/plans/{pid}/detect", json={})
            assert r.status_code in (200, 201, 202), r.text
        out = open(tmp_path / "worker.log", "w")
        worker = subprocess.Popen([sys.executable, "-m", "wits.cli", "worker"], stdout=out, stderr=subprocess.STDOUT,
                                  env={**os.environ, **env, "WITS_DATA_DIR": str(data)})
        try:
            deadline = time.monotonic() + 60
            while "taking jobs" not in (tmp_path / "worker.log").read_text():
                assert worker.poll() is None and time.monotonic() < deadline, (tmp_path / "worker.log").read_text()
                time.sleep(0.1)
        finally:
            worker.terminate()
            worker.wait(30)
    finally:
        server.stop()
    written = sorted(set(log.read_text().split("\n")) - {""})
    assert written, "the audit hook saw no write at all: it is not installed"
    stray = [p for p in written if not allowed(p, (data, cache, temp, tmp_path / "writes.log"))]
    assert stray == [], f"written outside the data and cache directories: {stray}"
