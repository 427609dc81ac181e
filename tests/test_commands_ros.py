"""The ROS 2 exports of a command sequence: a nav_msgs/Path and a nav2 FollowWaypoints goal, as YAML that
parses, in ROS's ENU convention (yaw counterclockwise from east = 90 deg - compass heading)."""
import math

import numpy as np
import pytest
import yaml

import wits
from wits.commands import nav2_waypoints_yaml, ros_path_yaml, sequence_for

FLAT = wits.Terrain.from_array(np.zeros((400, 400)), cell_size=0.1)
# Legs heading north (0), east (90), south (180), west (270) and south-east (135): yaws +90, 0, -90,
# 180 and -45, both signs.
ROUTE = [(10, 10), (10, 20), (20, 20), (20, 14), (14, 14), (20, 8)]
HEADINGS = [0.0, 90.0, 180.0, 270.0, 135.0]


@pytest.fixture(scope="module")
def seq():
    return sequence_for(FLAT, "m2020", ROUTE, step=0.5, start_heading_deg=300.0, plan_id=4, revision=9)


def forward(q) -> tuple[float, float]:
    """The body x axis rotated by the quaternion: (east, north) components."""
    x, y, z, w = q["x"], q["y"], q["z"], q["w"]
    return 1 - 2 * (y * y + z * z), 2 * (x * y + w * z)


def test_the_ros_path_has_the_start_and_every_command_end_stamped_with_its_time(seq):
    path = yaml.safe_load(ros_path_yaml(seq, frame_id="site"))
    assert path["header"]["frame_id"] == "site" and path["header"]["stamp"] == {"sec": 0, "nanosec": 0}
    poses = path["poses"]
    assert len(poses) == len(seq.commands) + 1
    expected = [seq.start] + [c.end for c in seq.commands]
    for got, want in zip(poses, expected):
        assert got["header"]["frame_id"] == "site"
        stamp = got["header"]["stamp"]
        assert stamp["sec"] + stamp["nanosec"] * 1e-9 == pytest.approx(want.t_s, abs=1e-9)
        assert 0 <= stamp["nanosec"] < 1_000_000_000 and isinstance(stamp["sec"], int)
        p = got["pose"]["position"]
        assert (p["x"], p["y"], p["z"]) == (pytest.approx(want.x), pytest.approx(want.y), 0.0)
        q = got["pose"]["orientation"]
        assert all(isinstance(q[k], float) for k in "xyzw")
        assert math.hypot(q["x"], q["y"], q["z"], q["w"]) == pytest.approx(1.0, abs=1e-8)
        yaw = math.degrees(2 * math.atan2(q["z"], q["w"]))
        assert (yaw - (90.0 - want.heading_deg) + 180.0) % 360.0 - 180.0 == pytest.approx(0.0, abs=1e-6)
        # Independently: the body's forward axis points along the compass heading (east = sin, north = cos).
        east, north = forward(q)
        h = math.radians(want.heading_deg)
        assert (east, north) == (pytest.approx(math.sin(h), abs=1e-8), pytest.approx(math.cos(h), abs=1e-8))


def test_yaw_takes_both_signs(seq):
    poses = yaml.safe_load(ros_path_yaml(seq))["poses"]
    ends = {round(c.end.heading_deg): poses[i + 1]["pose"]["orientation"] for i, c in enumerate(seq.commands)}
    half = math.sqrt(0.5)
    assert ends[0]["z"] == pytest.approx(half) and ends[0]["w"] == pytest.approx(half)        # north: yaw +90
    assert ends[90]["z"] == pytest.approx(0.0) and ends[90]["w"] == pytest.approx(1.0)        # east: yaw 0
    assert ends[180]["z"] == pytest.approx(-half) and ends[180]["w"] == pytest.approx(half)   # south: yaw -90
    assert abs(ends[270]["z"]) == pytest.approx(1.0) and ends[270]["w"] == pytest.approx(0.0)  # west: yaw 180
    yaw135 = math.degrees(2 * math.atan2(ends[135]["z"], ends[135]["w"]))
    assert yaw135 == pytest.approx(-45.0)                                                     # south-east


def test_the_nav2_goal_lists_every_waypoint_facing_its_leg(seq):
    text = nav2_waypoints_yaml(seq)
    goal = yaml.safe_load(text)
    assert set(goal) == {"poses"}
    poses = goal["poses"]
    assert [(p["pose"]["position"]["x"], p["pose"]["position"]["y"]) for p in poses] == \
        [pytest.approx(w) for w in ROUTE]
    faces = HEADINGS + [HEADINGS[-1]]       # each waypoint faces the leg leaving it; the last, the way it came
    for p, heading in zip(poses, faces):
        assert p["header"]["stamp"] == {"sec": 0, "nanosec": 0} and p["header"]["frame_id"] == "map"
        east, north = forward(p["pose"]["orientation"])
        h = math.radians(heading)
        assert (east, north) == (pytest.approx(math.sin(h), abs=1e-8), pytest.approx(math.cos(h), abs=1e-8))
    assert text.startswith("# nav2_msgs/action/FollowWaypoints goal: plan 4 revision 9")


def test_projected_coordinates_keep_their_digits():
    far = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1, origin=(4_123_400.0, -612_300.0))
    seq = sequence_for(far, "osr", [(4_123_405.123456, -612_305.5), (4_123_410.0, -612_302.25)], step=0.25)
    first = yaml.safe_load(ros_path_yaml(seq))["poses"][0]["pose"]["position"]
    assert (first["x"], first["y"]) == (4_123_405.123456, -612_305.5)


def test_a_bad_frame_name_is_refused_naming_it(seq):
    for bad in ("", "a\nb", "x" * 300):
        with pytest.raises(wits.InputError) as e:
            ros_path_yaml(seq, frame_id=bad)
        assert e.value.field == "frame_id"
