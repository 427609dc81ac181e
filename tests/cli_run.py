"""The ``wits`` command line run in this process: ``wits.cli.main(argv)`` with its output and exit code
captured like ``subprocess.run``'s.

A new interpreter per call costs a second or more of imports and numba's cache loading. Each CLI test
module still runs its main case as a real process (the installed entry point, its real exit status);
the other cases call the same ``main`` here (docs/testing.md).
"""
from __future__ import annotations

import contextlib
import io
import os
from dataclasses import dataclass


@dataclass
class Completed:
    returncode: int
    stdout: str
    stderr: str


@contextlib.contextmanager
def _environment(cwd, env):
    old_cwd, saved = os.getcwd(), {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    if cwd is not None:
        os.chdir(cwd)
    try:
        yield
    finally:
        os.chdir(old_cwd)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def run_wits(*args, cwd=None, **env) -> Completed:
    """``wits ARGS`` (in ``cwd``, with the extra environment ``env``) as :func:`wits.cli.main` runs it."""
    from wits.cli import main

    # Text streams over bytes, as a process's are: the CLI writes an export's bytes to sys.stdout.buffer.
    out, err = (io.TextIOWrapper(io.BytesIO(), encoding="utf-8", write_through=True) for _ in range(2))
    with _environment(cwd, env), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in args])
        except SystemExit as exc:  # argparse's usage errors, and --help
            code = exc.code if isinstance(exc.code, int) else 1
    return Completed(int(code or 0), out.buffer.getvalue().decode(), err.buffer.getvalue().decode())
