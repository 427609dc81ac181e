"""The tests' fork server (tests/forkserver.py) gives a child what a fresh ``python -m wits.cli`` gets:
its environment (``TMPDIR`` read again), its output file, its exit status, signals; a fresh
interpreter when the environment differs in what may have been read at import; and it forks from one
thread only."""
import os
import signal
import subprocess
import sys
import time

import forkserver
from server import Server, free_port


def stopped_by_sigterm(proc) -> int:
    proc.send_signal(signal.SIGTERM)
    return proc.wait(15)


def test_a_forked_server_has_its_settings_its_log_and_the_exit_status_of_a_real_one(tmp_path):
    tmp, data = tmp_path / "tmp", tmp_path / "forked"
    tmp.mkdir()
    data.mkdir()
    server = Server(data, TMPDIR=str(tmp), WITS_DEMO_PLAN="0")
    try:
        assert isinstance(server.proc, forkserver.ForkedProcess)
        with server.client() as admin:
            assert admin.get("/api/plans").json() == []  # WITS_DEMO_PLAN=0 was read
        assert f"127.0.0.1:{server.port}" in server._output()  # its own port, its own log
    finally:
        forked = stopped_by_sigterm(server.proc)
        server.log.close()
    (tmp_path / "real").mkdir()
    with open(tmp_path / "real.log", "w") as out:
        env = {**os.environ, "WITS_DATA_DIR": str(tmp_path / "real"), "WITS_PORT": str(free_port())}
        real = forkserver.start(["serve"], env, out, fresh=True)
    assert isinstance(real, subprocess.Popen)
    deadline = time.monotonic() + 120
    while "serving at" not in (tmp_path / "real.log").read_text():
        assert real.poll() is None and time.monotonic() < deadline, (tmp_path / "real.log").read_text()
        time.sleep(0.1)
    assert stopped_by_sigterm(real) == forked == -signal.SIGTERM


VIEW = """
import os, sys, tempfile
print(os.environ["WITS_SEEN"], tempfile.gettempdir(), os.getcwd(), sys.argv, flush=True)
print("to stderr", file=sys.stderr)
"""


def test_a_forked_child_sees_what_a_fresh_interpreter_sees(tmp_path):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = {**os.environ, "WITS_SEEN": "seen", "TMPDIR": str(tmp)}
    seen = {}
    for fresh in (False, True):
        with open(tmp_path / f"{fresh}.log", "w") as out:
            child = forkserver.start(["-c", VIEW], env, out, fresh=fresh)
        assert isinstance(child, subprocess.Popen if fresh else forkserver.ForkedProcess)
        assert child.wait(60) == 0
        seen[fresh] = (tmp_path / f"{fresh}.log").read_text()
    assert seen[False] == seen[True] == f"seen {tmp} {os.getcwd()} ['-c']\nto stderr\n"


def test_a_bad_command_exits_3_and_a_killed_child_minus_9(tmp_path):
    with open(tmp_path / "out.log", "w") as out:
        bad = forkserver.start(["no-such-command"], dict(os.environ), out)
    assert isinstance(bad, forkserver.ForkedProcess)
    assert bad.wait(30) == 3
    assert "invalid choice" in (tmp_path / "out.log").read_text()
    with open(tmp_path / "worker.log", "w") as out:
        worker = forkserver.start(["worker"], {**os.environ, "WITS_DATA_DIR": str(tmp_path)}, out)
    assert worker.poll() is None
    worker.kill()
    assert worker.wait(10) == -signal.SIGKILL and worker.poll() == -signal.SIGKILL


def test_an_environment_read_at_import_gets_a_fresh_interpreter(tmp_path):
    with open(tmp_path / "out.log", "w") as out:
        child = forkserver.start(["no-such-command"], {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}, out)
    assert isinstance(child, subprocess.Popen)
    assert child.wait(60) == 3


def test_the_fork_server_forks_from_its_only_thread():
    with open(os.devnull, "w") as out:
        forkserver.start(["no-such-command"], dict(os.environ), out).wait(30)
    assert os.listdir(f"/proc/{forkserver._server.proc.pid}/task") == [str(forkserver._server.proc.pid)]
