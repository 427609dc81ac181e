"""Telemetry import speed (docs/telemetry.md §6): a one-hour drive at 10 Hz (36,000 samples, every
column) read by wits.telemetry as CSV, as JSON lines and as a ROS 2 bag (Odometry and JointState at
10 Hz, .db3 and .mcap), each beside a plain read of the same file in the same run: the ``csv`` module
into floats, ``json.loads`` per line, and rosbags deserialising every message of the two topics with
nothing else (no checks, no quaternion, no joining).

The best of three runs of each, after one warm-up; wits' read includes every check of the contract
(sizes, unknown columns, finite values, increasing time, the MCAP chunk check, the temporary folder).
"""
from __future__ import annotations

import csv
import io
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from bag_writer import STORE, joint_state, odometry, quaternion, write_bag  # noqa: E402

from wits.telemetry import COLUMNS, WHEELS, from_columns, read, to_csv, to_jsonl  # noqa: E402

N, RATE_HZ = 36_000, 10.0
JOINTS = ["rocker_left", "rocker_right", "bogie_left", "bogie_right"] + [f"wheel_{w}" for w in WHEELS]


def drive_columns() -> dict:
    rng = np.random.default_rng(7)
    t = np.arange(N) / RATE_HZ
    heading = np.mod(np.cumsum(rng.normal(0, 0.2, N)), 360)
    step = 0.042 / RATE_HZ
    cols = {"t_s": t, "x": np.cumsum(step * np.sin(np.radians(heading))),
            "y": np.cumsum(step * np.cos(np.radians(heading))), "heading_deg": heading}
    for name in COLUMNS[4:]:
        cols[name] = rng.normal(0, 2, N)
    return cols


def best(fn, runs: int = 3) -> float:
    fn()
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def plain_csv(text: str) -> None:
    reader = csv.reader(io.StringIO(text))
    header = next(reader)
    columns = [[] for _ in header]
    for row in reader:
        for column, cell in zip(columns, row):
            column.append(float(cell) if cell else math.nan)


def plain_jsonl(text: str) -> None:
    for line in text.splitlines():
        json.loads(line)


def plain_bag(data: bytes, suffix: str) -> None:
    from rosbags.rosbag2 import Reader

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"bag{suffix}"
        path.write_bytes(data)
        with Reader(path) as reader:
            for connection, _t, raw in reader.messages():
                STORE.deserialize_cdr(raw, connection.msgtype)


def bag_of(cols: dict, storage: str) -> bytes:
    ns = (cols["t_s"] * 1e9).astype(np.int64)
    odom, joints = [], []
    for i in range(N):
        q = quaternion(90.0 - cols["heading_deg"][i], -cols["pitch_deg"][i], cols["roll_deg"][i])
        odom.append((int(ns[i]), odometry(int(ns[i]), float(cols["x"][i]), float(cols["y"][i]), float(cols["z"][i]), q)))
        positions = np.radians([cols[f"{j}_deg"][i] for j in JOINTS[:4]] + [0.0] * 6)
        velocities = np.radians([0.0] * 4 + [cols[f"wheel_rate_{w}_deg_s"][i] for w in WHEELS])
        joints.append((int(ns[i]) + 5_000_000, joint_state(int(ns[i]) + 5_000_000, JOINTS, positions, velocities)))
    return write_bag({"/odom": odom, "/joint_states": joints}, storage)


def main() -> None:
    cols = drive_columns()
    tel = from_columns(cols)
    csv_text, jsonl_text = to_csv(tel), to_jsonl(tel)
    rows = []
    for name, data, fmt, plain in (("CSV", csv_text.encode(), "csv", lambda: plain_csv(csv_text)),
                                   ("JSON lines", jsonl_text.encode(), "jsonl", lambda: plain_jsonl(jsonl_text))):
        ours = best(lambda: read(data, fmt))
        base = best(plain)
        rows.append((name, len(data), ours, base, "csv.reader + float()" if fmt == "csv" else "json.loads per line"))
    for storage in ("db3", "mcap"):
        t0 = time.perf_counter()
        data = bag_of(cols, storage)
        made = time.perf_counter() - t0
        back = read(data, "rosbag2")
        assert len(back) == N and np.allclose(back["heading_deg"][1:-1], tel["heading_deg"][1:-1], atol=1e-6)
        ours = best(lambda: read(data, "rosbag2"), runs=2)
        base = best(lambda: plain_bag(data, "." + storage), runs=2)
        rows.append((f"ROS 2 bag .{storage}", len(data), ours, base, "rosbags Reader + deserialize_cdr"))
        print(f"(bag .{storage} of {2 * N:,} messages written in {made:.1f} s)")
    print(f"telemetry import: a one-hour drive at 10 Hz, {N:,} samples x {len(COLUMNS)} columns")
    print(f"{'format':<16} {'size MB':>8} {'wits s':>8} {'plain s':>8} {'ratio':>6} {'wits rows/s':>12}  plain read")
    for name, size, ours, base, what in rows:
        print(f"{name:<16} {size / 1e6:>8.1f} {ours:>8.3f} {base:>8.3f} {ours / base:>6.2f} {N / ours:>12,.0f}  {what}")


if __name__ == "__main__":
    main()
