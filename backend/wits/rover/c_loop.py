"""A plain C loop doing the small-angle solver's per-pose work: the baseline of ``make bench``.

The C function below mirrors :func:`wits.rover.small_angle.solve_small_angle`
line by line (docs/design.md §5.2): the same bilinear heights at the six
wheel contacts, the same roll estimate, side chains, pitch, roll, tilt,
belly clearance and wheel step, the same flags, into the same arrays. It is
compiled on demand with the system ``cc -O2`` (no ``-ffast-math``, no
OpenMP) into a temporary directory and called through :mod:`ctypes` on one
thread. Nothing in the product uses it; it is the yardstick the numba
kernel is timed against, and ``tests/test_c_loop_reference.py`` checks the
two agree.
"""
from __future__ import annotations

import ctypes
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from ._c_loop_source import SOURCE

FLAGS = ("-O2", "-shared", "-fPIC", "-std=c99")

_D = ctypes.c_double
_L = ctypes.c_long
_P = ctypes.c_void_p


def compile_c_loop(workdir: str | Path | None = None, cc: str = "cc"):
    """Compile the C loop and return a function with the numba kernel's signature.

    Parameters
    ----------
    workdir : path, optional
        Where the source and the shared library go; a fresh temporary
        directory (kept for the life of the process) by default.
    cc : str
        The C compiler, found on ``PATH``.

    Returns
    -------
    callable
        ``solve(z, zmax, relief, x0, y0, dx, dy, xs, ys, heading, G, bxs, bys,
        bzb, limits, out, wheel_z, flags)``, the arguments of
        ``solve_small_angle``; it fills ``out`` (9, n), ``wheel_z`` (n, 6) and
        ``flags`` (n,) in place.

    Raises
    ------
    RuntimeError
        No C compiler, or the compile failed.
    """
    exe = shutil.which(cc)
    if exe is None:
        raise RuntimeError(f"no C compiler {cc!r} on PATH")
    work = Path(workdir) if workdir is not None else Path(tempfile.mkdtemp(prefix="wits-c-loop-"))
    src, lib = work / "small_angle.c", work / "small_angle.so"
    src.write_text(SOURCE)
    done = subprocess.run([exe, *FLAGS, "-o", str(lib), str(src), "-lm"], capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"cc failed: {done.stderr.strip()}")
    fn = ctypes.CDLL(str(lib)).solve_small_angle_c
    fn.restype = None
    fn.argtypes = [_P, _P, _P, _L, _L, _D, _D, _D, _D, _P, _P, _P, _L, _P, _P, _P, _L, _D, _P, _P, _P, _P]

    def solve(z, zmax, relief, x0, y0, dx, dy, xs, ys, heading, G, bxs, bys, bzb, limits, out, wheel_z, flags):
        grids = [np.ascontiguousarray(a, dtype=np.float32) for a in (z, zmax, relief)]
        if not all(g.shape == grids[0].shape for g in grids):
            raise ValueError("z, zmax and relief must have one shape")
        ins = [np.ascontiguousarray(a, dtype=np.float64) for a in (xs, ys, heading, G, bxs, bys, limits)]
        n, nb = ins[0].size, ins[4].size
        if out.shape != (9, n) or wheel_z.shape != (n, 6) or flags.shape != (n,):
            raise ValueError("output arrays have the wrong shape")
        for a, t in ((out, np.float64), (wheel_z, np.float64), (flags, np.uint8)):
            if a.dtype != t or not a.flags.c_contiguous:
                raise ValueError("outputs must be C-contiguous float64 (out, wheel_z) and uint8 (flags)")
        if ins[3].size != 18 or ins[6].size != 5 or ins[5].size != nb or ins[1].size != n or ins[2].size != n:
            raise ValueError("G must hold 18 numbers, limits 5, and the per-pose / belly arrays match")
        nr, nc = grids[0].shape
        fn(*(g.ctypes.data for g in grids), nr, nc, float(x0), float(y0), float(dx), float(dy),
           ins[0].ctypes.data, ins[1].ctypes.data, ins[2].ctypes.data, n, ins[3].ctypes.data,
           ins[4].ctypes.data, ins[5].ctypes.data, nb, float(bzb), ins[6].ctypes.data,
           out.ctypes.data, wheel_z.ctypes.data, flags.ctypes.data)

    return solve


__all__ = ["compile_c_loop", "FLAGS"]
