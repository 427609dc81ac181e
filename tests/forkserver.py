"""``wits serve`` and ``wits worker`` children forked from one process that has already imported wits
and loaded its compiled kernels: a test's server starts without paying Python's imports (about 2 s of
CPU) and numba's cache loads (about 1 s) again each time. About 80 servers start in a run.

The child runs the same ``wits.cli.main`` a ``python -m wits.cli`` process does, with its own
environment, output file and exit status; only what happens before ``main`` is skipped. So a child is
forked only when its environment differs from the fork server's in variables read at run time (the
``WITS_*`` settings, ``TMPDIR``, S3's ``AWS_*``, pytest's own). Anything else (``NUMBA_CACHE_DIR`` for a cold cache,
say) may have been read at import and gets a fresh interpreter (:func:`start`).

The fork server is single-threaded and never runs a parallel kernel, so a fork copies no thread's
half-held lock. It reaps its children and answers each status query; it exits when the worker that
started it does (end of file on its socket).
"""
from __future__ import annotations

import json
import os
import select
import signal
import socket
import subprocess
import sys
import threading

RUNTIME_PREFIXES = ("WITS_", "AWS_", "PYTEST_")
# rasterio sets the two CA bundles on import (from certifi), for GDAL and PROJ to read when they connect.
RUNTIME_NAMES = {"TMPDIR", "GDAL_CURL_CA_BUNDLE", "PROJ_CURL_CA_BUNDLE"}


def _differs_only_at_run_time(env: dict, base: dict) -> bool:
    keys = set(env) | set(base)
    return all(env.get(k) == base.get(k) or k.startswith(RUNTIME_PREFIXES) or k in RUNTIME_NAMES for k in keys)


class ForkedProcess:
    """The part of :class:`subprocess.Popen` the tests use, for a child of the fork server."""

    def __init__(self, server: "ForkServer", pid: int, args: list[str]):
        self._server = server
        self.pid = pid
        self.args = args
        self.returncode: int | None = None
        self._pidfd = os.pidfd_open(pid)

    def poll(self) -> int | None:
        if self.returncode is None and select.select([self._pidfd], [], [], 0)[0]:
            self._reap()
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        if self.returncode is None:
            if not select.select([self._pidfd], [], [], timeout)[0]:
                raise subprocess.TimeoutExpired(self.args, timeout)
            self._reap()
        return self.returncode

    def _reap(self) -> None:
        self.returncode = self._server.ask({"op": "reap", "pid": self.pid})["code"]
        os.close(self._pidfd)

    def send_signal(self, sig: int) -> None:
        if self.returncode is None:
            os.kill(self.pid, sig)

    def terminate(self) -> None:
        self.send_signal(signal.SIGTERM)

    def kill(self) -> None:
        self.send_signal(signal.SIGKILL)


READY_S = 900.0  # its kernels compiled on a cold cache (a module run alone in a fresh clone): minutes
ANSWER_S = 60.0  # a fork or a reap


class ForkServer:
    """The worker's fork server, started on first use (:func:`start`)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.env = dict(os.environ)
        self.sock, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self.proc = subprocess.Popen([sys.executable, __file__, str(theirs.fileno())], pass_fds=[theirs.fileno()],
                                     stdin=subprocess.DEVNULL)
        theirs.close()
        self.sock.settimeout(READY_S)
        self.ask({"op": "ready"})  # its imports and kernels loaded
        self.sock.settimeout(ANSWER_S)

    def ask(self, request: dict, fds: list[int] = ()) -> dict:
        with self.lock:  # servers started from threads at once (test_startup_race): one question at a time
            socket.send_fds(self.sock, [json.dumps(request).encode()], list(fds))
            answer = self.sock.recv(1 << 16)
        if not answer:
            raise RuntimeError(f"the fork server exited ({self.proc.wait()})")
        return json.loads(answer)

    def spawn(self, argv: list[str], env: dict, out_fd: int) -> ForkedProcess:
        pid = self.ask({"op": "spawn", "argv": argv, "env": env, "cwd": os.getcwd()}, [out_fd])["pid"]
        return ForkedProcess(self, pid, argv)


_server: ForkServer | None = None
_starting = threading.Lock()


def start(argv: list[str], env: dict, stdout, fresh: bool = False) -> subprocess.Popen | ForkedProcess:
    """``python -m wits.cli *argv`` (or ``python -c CODE`` for ``["-c", CODE]``) with ``env``, its output
    (and errors) to the open file ``stdout``: forked from the fork server when ``env`` allows it, else
    (or when ``fresh``) a fresh interpreter."""
    global _server
    with _starting:
        alive = _server is not None and _server.proc.poll() is None
        if fresh or not _differs_only_at_run_time(env, _server.env if alive else os.environ):
            command = argv if argv[0] == "-c" else ["-m", "wits.cli", *argv]
            return subprocess.Popen([sys.executable, *command], env=env, stdout=stdout, stderr=subprocess.STDOUT)
        if not alive:
            _server = ForkServer()
        server = _server
    stdout.flush()
    return server.spawn(argv, env, stdout.fileno())


# ---- the fork server's side ------------------------------------------------------------------------

def _preload() -> None:
    """What a server imports on its way to ready (measured: the modules a forked child still imported),
    and its kernels but the one on the thread pool."""
    import importlib

    for name in PRELOAD:
        importlib.import_module(name)
    from wits.cli import _parser
    from wits.warmup import warm_up

    _parser()  # imports the command modules
    warm_up(threads=False)


PRELOAD = ["wits.api", "wits.cli", "wits.jobs.kinds", "wits.api.protocol", "wits.terrain.synthetic",
           "wits.terrain.pyramid", "wits.terrain.rendering", "uvicorn", "uvicorn.lifespan.on",
           "uvicorn.loops.uvloop", "uvicorn.protocols.http.httptools_impl",
           "uvicorn.protocols.websockets.websockets_sansio_impl", "alembic.command", "alembic.config",
           "alembic.runtime.migration", "alembic.autogenerate", "mako.exceptions", "sqlalchemy.dialects.sqlite",
           "sqlalchemy.dialects.postgresql.psycopg", "scipy.fft", "rasterio.shutil"]


def _child(sock: socket.socket, request: dict, out_fd: int) -> None:
    code = 1
    try:
        sock.close()
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        os.dup2(out_fd, 1)
        os.dup2(out_fd, 2)
        os.close(null)
        os.close(out_fd)
        os.environ.clear()
        os.environ.update(request["env"])
        import tempfile

        tempfile.tempdir = None  # TMPDIR is read again
        os.chdir(request["cwd"])
        argv = request["argv"]
        if argv[0] == "-c":  # python -c CODE, for tests/test_forkserver.py to compare a child's view
            sys.argv = ["-c", *argv[2:]]
            exec(argv[1], {"__name__": "__main__"})
            code = 0
        else:
            sys.argv = [sys.executable, "-m", "wits.cli", *argv]
            from wits.cli import main

            code = main(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except BaseException:
        import traceback

        traceback.print_exc()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


def _serve(fd: int) -> None:
    sock = socket.socket(fileno=fd)
    _preload()
    while True:
        try:
            message, fds, _, _ = socket.recv_fds(sock, 1 << 20, 4)
        except OSError:
            return
        if not message:
            return  # the worker has gone
        request = json.loads(message)
        if request["op"] == "ready":
            answer = {}
        elif request["op"] == "spawn":
            sys.stdout.flush()
            sys.stderr.flush()
            pid = os.fork()
            if pid == 0:
                _child(sock, request, fds[0])
            os.close(fds[0])
            answer = {"pid": pid}
        else:  # reap: the child has exited (its pidfd said so), so this does not block
            answer = {"code": os.waitstatus_to_exitcode(os.waitpid(request["pid"], 0)[1])}
        sock.send(json.dumps(answer).encode())


if __name__ == "__main__":
    _serve(int(sys.argv[1]))
