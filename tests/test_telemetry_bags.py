"""ROS 2 bags written here with rosbags' writer (Odometry at 10 Hz, JointState at 25 Hz) read back as
telemetry, checked against the values written: positions, headings from yaws of known sign, roll and
pitch of the docs/design.md §3.6 signs (found by turning the body axes, not by the reader's formulas),
joints interpolated onto the odometry times, and the bad bags refused naming the topic or the file."""
import math
import struct

import numpy as np
import pytest

from bag_writer import joint_state, odometry, quaternion, rotate, write_bag
from wits.errors import InputError
from wits.telemetry import read
from wits.telemetry.bags import DEFAULT_JOINT_MAP, read_bag
from wits.telemetry.mcap_check import MAX_CHUNK_BYTES, check_mcap

ODOM_NS, JOINT_NS = 100_000_000, 40_000_000  # 10 Hz and 25 Hz
START = 1_700_000_000 * 10**9 + 123  # header stamps of a real clock: t_s counts from the first odometry
YAW, ROLL, PITCH = 30.0, 10.0, 4.0
JOINT_NAMES = ["rocker_left", "rocker_right_joint", "bogie_left", "bogie_right", "wheel_left_front",
               "wheel_right_rear_joint", "arm_shoulder"]


def rocker(t):  # rad, linear in time: interpolation onto the odometry times is exact
    return 0.02 * t


def _drive_bag(storage="db3", n=30, topics=("/odom", "/joint_states"), joints_first_ns=0):
    """The rover drives 5 cm per sample along the yaw's direction, rolled and pitched."""
    q = quaternion(YAW, PITCH, ROLL)
    odom = [(START + i * ODOM_NS, odometry(START + i * ODOM_NS, 0.05 * i * math.cos(math.radians(YAW)),
                                           0.05 * i * math.sin(math.radians(YAW)), 0.9, q)) for i in range(n)]
    joints = []
    for k in range(int(n * ODOM_NS / JOINT_NS) + 1):
        t_ns = joints_first_ns + k * JOINT_NS
        t = t_ns / 1e9
        joints.append((START + t_ns, joint_state(START + t_ns, JOINT_NAMES,
                                                 [rocker(t), -rocker(t), 0.5 * rocker(t), 0.1, 0.0, 0.0, 3.0],
                                                 [0, 0, 0, 0, 0.8, -0.8, 0])))
    messages = {"/odom": odom, "/joint_states": joints}
    return write_bag({t: messages[t] for t in topics}, storage)


@pytest.mark.parametrize("storage", ["db3", "mcap"])
def test_a_bag_reads_back_as_the_values_written(storage):
    tel = read(_drive_bag(storage), "rosbag2")
    assert len(tel) == 30
    np.testing.assert_allclose(tel["t_s"], np.arange(30) * 0.1, atol=1e-9)
    np.testing.assert_allclose(tel["x"], 0.05 * np.arange(30) * math.cos(math.radians(YAW)))
    np.testing.assert_allclose(tel["z"], 0.9)
    # The heading of the motion itself (docs/design.md §3.4: atan2(dx, dy)), 60° for a yaw of +30°.
    dx, dy = np.diff(tel["x"])[0], np.diff(tel["y"])[0]
    assert math.degrees(math.atan2(dx, dy)) == pytest.approx(60.0)
    np.testing.assert_allclose(tel["heading_deg"], 60.0, atol=1e-9)
    # §3.6 by the body's axes in the world: roll > 0 is the left side up, pitch > 0 the nose up.
    q = quaternion(YAW, PITCH, ROLL)
    left, forward = rotate(q, [0, 1, 0]), rotate(q, [1, 0, 0])
    assert left[2] > 0 and forward[2] < 0  # this bag: left side up (right side down), nose down
    tilt_left = math.degrees(math.asin(left[2] / math.cos(math.asin(forward[2]))))
    np.testing.assert_allclose(tel["roll_deg"], tilt_left, atol=1e-9)
    np.testing.assert_allclose(tel["pitch_deg"], math.degrees(math.asin(forward[2])), atol=1e-9)
    assert tel["roll_deg"][0] == pytest.approx(ROLL) and tel["pitch_deg"][0] == pytest.approx(-PITCH)
    # Joints at 25 Hz onto the 10 Hz rows; rad -> deg, rad/s -> deg/s, an unmapped joint (the arm) left out.
    t = tel["t_s"]
    np.testing.assert_allclose(tel["rocker_left_deg"], np.degrees(rocker(t)), atol=1e-9)
    np.testing.assert_allclose(tel["rocker_right_deg"], -np.degrees(rocker(t)), atol=1e-9)
    np.testing.assert_allclose(tel["bogie_left_deg"], np.degrees(0.5 * rocker(t)), atol=1e-9)
    np.testing.assert_allclose(tel["wheel_rate_left_front_deg_s"], math.degrees(0.8))
    np.testing.assert_allclose(tel["wheel_rate_right_rear_deg_s"], -math.degrees(0.8))
    assert np.isnan(tel["wheel_rate_left_middle_deg_s"]).all() and np.isnan(tel["slip_left_front"]).all()


def test_joints_are_not_extrapolated_before_they_are_heard():
    tel = read_bag(_drive_bag(joints_first_ns=250_000_000))
    heard = tel["t_s"] >= 0.25
    assert np.isnan(tel["rocker_left_deg"][~heard]).all() and np.isfinite(tel["rocker_left_deg"][heard]).all()


def test_a_joint_map_given_replaces_the_default_and_signs_flip():
    tel = read_bag(_drive_bag(), joint_map="rocker_left=-rocker_left_deg,wheel_left_front=wheel_rate_left_middle_deg_s")
    np.testing.assert_allclose(tel["rocker_left_deg"], -np.degrees(rocker(tel["t_s"])), atol=1e-9)
    np.testing.assert_allclose(tel["wheel_rate_left_middle_deg_s"], math.degrees(0.8))
    assert np.isnan(tel["rocker_right_deg"]).all()  # not in the map given
    assert DEFAULT_JOINT_MAP["wheel_left_front_joint"] == "wheel_rate_left_front_deg_s"
    with pytest.raises(InputError, match="'hip'") as err:
        read_bag(_drive_bag(), joint_map="hip=rocker_left_deg")
    assert err.value.field == "joint_map"
    with pytest.raises(InputError) as err:
        read_bag(_drive_bag(), joint_map="rocker_left=rocker_left")
    assert err.value.field == "joint_map"


@pytest.mark.parametrize("case, field, words", [
    ("only odometry", "joint_topic", "'/joint_states'"),
    ("only joints", "odometry_topic", "'/odom'"),
    ("other topic name", "odometry_topic", "'/rover/odom'"),
    ("not a bag", "file", "not a ROS 2 bag"),
    ("truncated db3", "file", "cannot be read"),
    ("truncated mcap", "file", "MCAP"),
    ("empty", "file", "not a ROS 2 bag"),
])
def test_bad_bags_are_refused_naming_the_topic_or_the_file(case, field, words):
    kwargs = {}
    if case == "only odometry":
        data = _drive_bag(topics=("/odom",))
    elif case == "only joints":
        data = _drive_bag(topics=("/joint_states",))
    elif case == "other topic name":
        data, kwargs = _drive_bag(), {"odometry_topic": "/rover/odom"}
    elif case == "not a bag":
        data = b"t_s,x,y,heading_deg\n0,0,0,0\n"
    elif case == "truncated db3":
        data = _drive_bag()[:5000]
    elif case == "truncated mcap":
        data = _drive_bag("mcap")[:3000]
    else:
        data = b""
    with pytest.raises(InputError) as err:
        read(data, "rosbag2", **kwargs)
    assert err.value.field == field and words in err.value.message, err.value


def test_odometry_only_when_asked():
    tel = read(_drive_bag(topics=("/odom",)), "rosbag2", joint_topic="")
    assert len(tel) == 30 and np.isnan(tel["rocker_left_deg"]).all()


def test_an_odometry_time_that_goes_back_names_the_message():
    q = quaternion()
    # Received in order, stamped out of order (the stamps are the measurement times that count).
    odom = [((k + 1) * ODOM_NS, odometry(t, 0.0, 0.1 * k, 0.0, q))
            for k, t in enumerate([0, ODOM_NS, 3 * ODOM_NS, 2 * ODOM_NS])]
    with pytest.raises(InputError) as err:
        read_bag(write_bag({"/odom": odom}), joint_topic="")
    assert err.value.field == "/odom message 4: t_s"


def _chunk(declared: int, records: bytes, compression: bytes = b"zstd") -> bytes:
    content = struct.pack("<QQQI", 0, 0, declared, 0) + struct.pack("<I", len(compression)) + compression \
        + struct.pack("<Q", len(records)) + records
    return bytes([6]) + struct.pack("<Q", len(content)) + content


def test_a_decompression_bomb_is_refused_before_rosbags_inflates_it():
    from backports import zstd

    bomb = zstd.compress(b"\0" * (8 * 2**20))  # 8 MiB of zeros in a few hundred bytes
    assert len(bomb) < 2000
    magic = b"\x89MCAP0\r\n"
    with pytest.raises(InputError, match="more than the 1,000 bytes it declares"):
        check_mcap(magic + _chunk(1000, bomb))
    with pytest.raises(InputError, match="over"):
        check_mcap(magic + _chunk(MAX_CHUNK_BYTES + 1, bomb))
    with pytest.raises(InputError, match="unknown chunk compression"):
        check_mcap(magic + _chunk(10, b"x", b"bz2"))
    check_mcap(magic + _chunk(8 * 2**20, bomb))  # honest about its size: let through
    with pytest.raises(InputError) as err:
        read_bag(magic + _chunk(1000, bomb))
    assert err.value.field == "file"


def test_damaged_files_of_every_format_are_refused_as_input_errors_only():
    """Truncated and byte-flipped bags and text files (a fixed seed): each reads or is an InputError, never
    another exception (which the API would answer 500)."""
    import random

    from test_telemetry_text import drive
    from wits.telemetry import from_columns, to_csv, to_jsonl

    rng = random.Random(5)
    tel = from_columns(drive(10))
    bases = [("rosbag2", _drive_bag("db3", n=6)), ("rosbag2", _drive_bag("mcap", n=6)),
             ("csv", to_csv(tel).encode()), ("jsonl", to_jsonl(tel).encode())]
    for fmt, data in bases:
        for _ in range(40):
            damaged = bytearray(data)
            if rng.random() < 0.3:
                damaged = damaged[:rng.randrange(len(damaged))]
            else:
                for _ in range(rng.randint(1, 8)):
                    damaged[rng.randrange(len(damaged))] = rng.randrange(256)
            try:
                read(bytes(damaged), fmt)
            except InputError:
                pass
