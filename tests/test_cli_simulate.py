"""``wits simulate`` on files written here: exit codes, summary, poses CSV, bad input. The clear drive and
the collision run as real processes (the installed ``wits``, its exit status); the other cases call the
same ``wits.cli.main`` in this process (tests/cli_run.py).

The terrain is a plane in EPSG:32611 (100 x 100 m, 0.5 m cells), so every expected
number follows from the construction: heights on a plane, the rover's footprint from
its preset's wheel positions, sample counts from the step.
"""
import csv
import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

import wits
from cli_run import run_wits

WITS = Path(__file__).resolve().parents[1] / ".venv" / "bin" / "wits"
X0, Y_NORTH, CELL, N = 500_000.0, 4_000_100.0, 0.5, 200
Z0, SLOPE = 2.0, 0.02  # z = Z0 + SLOPE * (x - X0): gently up to the east (low heights: float32 keeps them exact enough)
ROUTE_Y = 4_000_050.0
ROVER = wits.rovers.get("m2020")
HALF_WIDTH = max(w.y for w in (ROVER.wheels.front, ROVER.wheels.middle, ROVER.wheels.rear)) + ROVER.wheel_width / 2
WHEELS = ("left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear")


def write_dem(path: Path, z: np.ndarray) -> Path:
    import rasterio
    from rasterio.transform import from_origin

    with rasterio.open(path, "w", driver="GTiff", width=N, height=N, count=1, dtype="float32", crs="EPSG:32611",
                       transform=from_origin(X0, Y_NORTH, CELL, CELL)) as ds:
        ds.write(z.astype(np.float32), 1)
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("simulate")
    centres = X0 + CELL / 2 + CELL * np.arange(N)
    write_dem(d / "dtm.tif", np.tile(Z0 + SLOPE * (centres - X0), (N, 1)))
    # A side slope of 40 degrees across the route: the rover rolls 40 deg, beyond its 30 deg tilt limit.
    rows_y = Y_NORTH - CELL / 2 - CELL * np.arange(N)
    write_dem(d / "steep.tif", np.tile((math.tan(math.radians(40)) * (rows_y - rows_y.min()))[:, None], (1, N)))
    (d / "wp.csv").write_text(f"x,y\n{X0 + 10},{ROUTE_Y}\n{X0 + 90},{ROUTE_Y}\n")
    return d


def wits_simulate(d: Path, *args: str, terrain: str = "dtm.tif", process: bool = False):
    argv = ["simulate", "--terrain", str(d / terrain), *args]
    if not process:
        return run_wits(*argv, cwd=d)
    return subprocess.run([str(WITS), *argv], capture_output=True, text=True, timeout=120, cwd=d)


def hazards_csv(d: Path, name: str, rows: list[tuple]) -> str:
    (d / name).write_text("x,y,radius,comment\n" + "".join(f"{x},{y},{r},{c}\n" for x, y, r, c in rows))
    return str(d / name)


def read_poses(path: Path) -> tuple[list[dict], dict]:
    with path.open(newline="") as f:
        table = list(csv.DictReader(f))
    return table, {k: np.array([float(r[k]) for r in table]) for k in table[0] if k != "hazard_class"}


def test_a_clear_path_exits_0_and_the_poses_follow_the_plane(files):
    far = hazards_csv(files, "far.csv", [(X0 + 50, ROUTE_Y + 30, 2.0, "far away")])
    run = wits_simulate(files, "--waypoints", "wp.csv", "--hazards", far, "--poses", "poses.csv", "--mode",
                        "small_angle", process=True)
    assert run.returncode == 0, run.stderr
    assert "80.00 m in 1601 samples" in run.stdout and "verdict      safe (exit 0)" in run.stdout
    table, col = read_poses(files / "poses.csv")
    assert len(table) == math.ceil(80 / 0.05) + 1  # one row per sample, both ends included
    expected = {"s", "x", "y", "z", "ground_z", "heading_deg", "pitch_deg", "roll_deg", "tilt_deg", "rocker_left_deg",
                "rocker_right_deg", "bogie_left_deg", "bogie_right_deg", "clearance_m", "wheel_step_m", "margin_m",
                "hazard_class", "nearest_hazard", "flags", "leg", *(f"wheel_z_{w}" for w in WHEELS)}
    assert set(table[0]) == expected
    assert np.allclose(col["x"], np.linspace(X0 + 10, X0 + 90, 1601)) and np.all(col["heading_deg"] == 90)
    assert np.allclose(col["roll_deg"], 0, atol=1e-9) and np.all(col["flags"] == 0)
    assert np.allclose(col["ground_z"], Z0 + SLOPE * (col["x"] - X0), atol=1e-4)  # the plane under the body
    assert {r["hazard_class"] for r in table} == {"safe"} and np.all(col["nearest_hazard"] == 0)
    # docs/design.md §5: heading east, the body's x is east and its y north; each axle is a wheel radius
    # above the plane straight below its nominal position.
    for w, axle in zip(WHEELS, [ROVER.wheels.front, ROVER.wheels.middle, ROVER.wheels.rear] * 2):
        ground = Z0 + SLOPE * (col["x"] + axle.x - X0)
        assert np.allclose(col[f"wheel_z_{w}"], ground + ROVER.wheel_radius, atol=1e-4), w
    # The exact solver, the default: on a plane the body pitches by the plane's angle, atan(slope).
    run = wits_simulate(files, "--waypoints", "wp.csv", "--poses", "exact.csv")
    assert run.returncode == 0, run.stderr
    _, exact = read_poses(files / "exact.csv")
    assert np.allclose(exact["pitch_deg"], math.degrees(math.atan(SLOPE)), atol=1e-5)
    assert np.all(np.isinf(exact["margin_m"]))  # no hazards: no margin


def test_a_hazard_between_safe_and_collision_distance_exits_1(files):
    # Beside the route: 0.6 m from the footprint's side (safe 1.0, collision 0.3).
    rock = hazards_csv(files, "rock.csv", [(X0 + 50, ROUTE_Y + HALF_WIDTH + 0.5 + 0.6, 0.5, "rock")])
    run = wits_simulate(files, "--waypoints", "wp.csv", "--hazards", rock, "--json")
    assert run.returncode == 1, run.stderr
    out = json.loads(run.stdout)
    assert out["verdict"] == "risky" and out["exit_code"] == 1
    assert [g["class"] for g in out["segments"]] == ["safe", "risky", "safe"]
    risky = out["segments"][1]
    assert risky["start_s"] < 40 < risky["end_s"] and out["summary"]["collision_m"] == 0
    text = wits_simulate(files, "--waypoints", "wp.csv", "--hazards", rock)
    assert text.returncode == 1 and '"rock", margin 0.60 m' in text.stdout


def test_geojson_waypoints_and_hazards_read_like_csv(files):
    line = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "LineString",
                                         "coordinates": [[X0 + 10, ROUTE_Y], [X0 + 90, ROUTE_Y]]}}]}
    rock = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "Point", "coordinates": [X0 + 50, ROUTE_Y + HALF_WIDTH + 1.1]},
         "properties": {"radius": 0.5, "comment": "rock"}}]}
    (files / "wp.geojson").write_text(json.dumps(line))
    (files / "hz.geojson").write_text(json.dumps(rock))
    run = wits_simulate(files, "--waypoints", "wp.geojson", "--hazards", "hz.geojson", "--json")
    assert run.returncode == 1, run.stderr
    assert json.loads(run.stdout)["summary"]["samples"] == 1601


def test_a_path_through_a_hazard_exits_2(files):
    boulder = hazards_csv(files, "boulder.csv", [(X0 + 50, ROUTE_Y, 1.0, "boulder")])
    run = wits_simulate(files, "--waypoints", "wp.csv", "--hazards", boulder, "--json", process=True)
    assert run.returncode == 2, run.stderr
    out = json.loads(run.stdout)
    assert out["verdict"] == "collision" and out["summary"]["collision_m"] > 2.0 and out["violations"] == []


def test_a_side_slope_beyond_the_tilt_limit_exits_2(files):
    run = wits_simulate(files, "--waypoints", "wp.csv", "--json", terrain="steep.tif")
    assert run.returncode == 2, run.stderr
    out = json.loads(run.stdout)
    assert out["verdict"] == "violation" and out["summary"]["worst_class"] == "safe"
    tilt = [v for v in out["violations"] if v["flag"] == "tilt"]
    assert tilt and tilt[0]["start_s"] == 0 and tilt[0]["end_s"] == pytest.approx(80)
    text = wits_simulate(files, "--waypoints", "wp.csv", terrain="steep.tif")
    assert text.returncode == 2 and "tilt" in text.stdout and "exit 2" in text.stdout


def test_a_custom_rover_from_a_json_file(files):
    (files / "rover.json").write_text(wits.rovers.get("msl").model_dump_json())
    run = wits_simulate(files, "--waypoints", "wp.csv", "--rover", "rover.json", "--json")
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["rover"] == "msl"
    broken = json.loads(wits.rovers.get("msl").model_dump_json())
    broken["wheel_radius"] = -1
    (files / "broken.json").write_text(json.dumps(broken))
    bad = wits_simulate(files, "--waypoints", "wp.csv", "--rover", "broken.json")
    assert bad.returncode == 3 and "broken.json" in bad.stderr and "wheel_radius" in bad.stderr


@pytest.mark.parametrize("case, args, says", [
    ("missing terrain", ["--waypoints", "wp.csv"], ["nope.tif", "no such file"]),
    ("missing waypoints", ["--waypoints", "absent.csv"], ["--waypoints", "absent.csv", "no such file"]),
    ("unknown rover", ["--waypoints", "wp.csv", "--rover", "curiosity2"], ["--rover", "unknown rover 'curiosity2'"]),
    ("bad option", ["--waypoints", "wp.csv", "--step", "fast"], ["--step", "invalid float value"]),
    ("bad step", ["--waypoints", "wp.csv", "--step", "-1"], ["--step"]),
    ("bad distances", ["--waypoints", "wp.csv", "--safe-distance", "0.2"], ["--safe-distance"]),
    ("missing option", ["--hazards", "x.csv"], ["--waypoints"]),
])
def test_bad_input_exits_3_naming_it(files, case, args, says):
    terrain = "nope.tif" if case == "missing terrain" else "dtm.tif"
    run = wits_simulate(files, *args, terrain=terrain)
    assert run.returncode == 3, (case, run.stdout, run.stderr)
    assert all(s in run.stderr for s in says), (case, run.stderr)
    assert "Traceback" not in run.stderr and run.stdout == ""


def test_bad_rows_exit_3_naming_the_file_line_and_field(files):
    (files / "bad_wp.csv").write_text(f"x,y\n{X0 + 10},{ROUTE_Y}\n{X0 + 90},north\n")
    run = wits_simulate(files, "--waypoints", "bad_wp.csv")
    assert run.returncode == 3 and "bad_wp.csv" in run.stderr and "line 3 (y)" in run.stderr, run.stderr
    assert "Traceback" not in run.stderr and run.stdout == ""
    (files / "outside.csv").write_text(f"x,y\n{X0 + 10},{ROUTE_Y}\n{X0 + 500},{ROUTE_Y}\n")
    run = wits_simulate(files, "--waypoints", "outside.csv")
    assert run.returncode == 3 and "line 3" in run.stderr and "outside the terrain" in run.stderr, run.stderr
    zero = hazards_csv(files, "zero.csv", [(X0 + 50, ROUTE_Y, 1.0, "ok"), (X0 + 60, ROUTE_Y, 0, "flat")])
    run = wits_simulate(files, "--waypoints", "wp.csv", "--hazards", zero)
    assert run.returncode == 3 and "line 3 (radius)" in run.stderr, run.stderr
    (files / "noradius.geojson").write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "Point", "coordinates": [X0 + 50, ROUTE_Y]}, "properties": {}}]}))
    run = wits_simulate(files, "--waypoints", "wp.csv", "--hazards", "noradius.geojson")
    assert run.returncode == 3 and "radius is missing" in run.stderr, run.stderr
    (files / "one.csv").write_text(f"x,y\n{X0 + 10},{ROUTE_Y}\n")
    run = wits_simulate(files, "--waypoints", "one.csv")
    assert run.returncode == 3 and "at least two waypoints" in run.stderr, run.stderr
    assert "Traceback" not in run.stderr
