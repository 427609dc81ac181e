"""Telemetry columns, CSV and JSON lines: the round trips, and the bad-file corpus of each format
(written here), each refused naming its line and field, with nothing returned."""
import json
import math

import numpy as np
import pytest

from wits.errors import ImportRowsError, InputError
from wits.rover.geometry import WHEEL_NAMES
from wits.telemetry import COLUMNS, WHEELS, Telemetry, from_columns, read, read_csv, read_jsonl, to_csv, to_jsonl


def drive(n=50, **extra):
    """A drive of known values: 0.1 m/s east-north-east at 10 Hz, every column filled."""
    t = np.arange(n) / 10.0
    cols = {"t_s": t, "x": 0.1 * t * math.sin(math.radians(70)), "y": 0.1 * t * math.cos(math.radians(70)),
            "heading_deg": np.full(n, 70.0), "z": 0.9 + 0.01 * np.sin(t), "roll_deg": np.linspace(-2, 2, n),
            "pitch_deg": np.linspace(3, -1, n), "rocker_left_deg": np.sin(t), "rocker_right_deg": -np.sin(t),
            "bogie_left_deg": np.cos(t) / 3, "bogie_right_deg": -np.cos(t) / 7}
    for k, w in enumerate(WHEELS):
        cols[f"wheel_rate_{w}_deg_s"] = np.full(n, 21.8 + k)
        cols[f"slip_{w}"] = np.full(n, 0.01 * k)
    cols.update(extra)
    return cols


def test_the_columns_are_the_contract_and_the_wheel_order_is_design_3_7():
    assert WHEELS == WHEEL_NAMES
    assert COLUMNS[:4] == ("t_s", "x", "y", "heading_deg") and len(COLUMNS) == 4 + 7 + 12


def test_from_columns_holds_float64_fills_the_absent_with_nan_and_wraps_the_heading():
    tel = from_columns({"t_s": [0, 1, 2], "x": [0, 3, 6], "y": [0, 4, 8], "heading_deg": [-90, 360, 725]})
    assert tel["heading_deg"].tolist() == [270.0, 0.0, 5.0]
    assert np.isnan(tel["z"]).all() and tel["z"].dtype == np.float64
    assert (len(tel), tel.duration_s, tel.distance_m) == (3, 2.0, 10.0)
    with pytest.raises(ValueError):
        tel["x"][0] = 1.0  # held, not shared


@pytest.mark.parametrize("change, field", [
    ({"roll": [0, 0]}, "roll"),                               # unknown column: refused, not ignored
    ({"heading_deg": None}, "heading_deg"),                   # a required column missing
    ({"x": [0, 1, 2]}, "x"),                                  # lengths differ
    ({"t_s": [0, 0]}, "sample 2: t_s"),                       # time does not increase
    ({"t_s": [1, 0.5]}, "sample 2: t_s"),                     # time goes back
    ({"y": [0, math.nan]}, "sample 2: y"),                    # NaN in a required column
    ({"z": [0, math.inf]}, "sample 2: z"),                    # infinity anywhere
    ({"t_s": [0], "x": [0], "y": [0], "heading_deg": [0]}, "t_s"),  # one sample is no drive
])
def test_from_columns_refuses(change, field):
    cols = {"t_s": [0, 1], "x": [0, 1], "y": [0, 0], "heading_deg": [90, 90]}
    cols.update(change)
    cols = {k: v for k, v in cols.items() if v is not None}
    with pytest.raises(InputError) as err:
        from_columns(cols)
    assert err.value.field == field


def test_csv_round_trip_is_exact_and_keeps_missing_values_missing():
    cols = drive()
    cols["z"][[3, 7]] = np.nan
    tel = from_columns(cols)
    back = read_csv(to_csv(tel).encode())
    assert back.present() == list(COLUMNS)
    for name in COLUMNS:
        np.testing.assert_array_equal(back[name], tel[name], err_msg=name)
    # A file with only the required columns: the others are NaN, and written back it stays that small.
    small = read_csv("t_s,x,y,heading_deg\r\n0,0,0,0\r\n0.1,0,0.01,0\r\n\r\n")
    assert small.present() == ["t_s", "x", "y", "heading_deg"] and to_csv(small).count("\n") == 3


def test_jsonl_round_trip_is_exact():
    tel = from_columns(drive())
    text = to_jsonl(tel)
    assert json.loads(text.splitlines()[0])["t_s"] == 0.0
    back = read_jsonl(text.encode())
    for name in COLUMNS:
        np.testing.assert_array_equal(back[name], tel[name], err_msg=name)
    assert read(text.encode(), "jsonl")["x"].tolist() == tel["x"].tolist()


def test_a_jsonl_column_left_out_or_null_is_nan_there():
    tel = read_jsonl(b'{"t_s": 0, "x": 0, "y": 0, "heading_deg": 0}\n\n'
                     b'{"t_s": 1, "x": 0, "y": 1, "heading_deg": 0, "z": 2}\n'
                     b'{"t_s": 2, "x": 0, "y": 2, "heading_deg": 0, "z": null}\n')
    assert np.array_equal(tel["z"], [np.nan, 2.0, np.nan], equal_nan=True)


HEADER = "t_s,x,y,heading_deg,z\n"
CSV_CORPUS = {  # name: (file, the field the error names)
    "empty": (b"", "file"),
    "only blank lines": (b"\n\n\n", "file"),
    "truncated": (HEADER + "0,0,0,90,1\n0.1,0.01,0,90,1\n0.2,0.02", "line 4"),
    "a non-numeric cell": (HEADER + "0,0,0,90,1\n0.1,zero,0,90,1\n", "line 3: x"),
    "an empty required cell": (HEADER + "0,0,0,90,1\n0.1,,0,90,1\n", "line 3: x"),
    "NaN in a required column": (HEADER + "0,0,0,90,1\n0.1,0,nan,90,1\n", "line 3: y"),
    "infinity": (HEADER + "0,0,0,90,1\n0.1,0,0,90,inf\n", "line 3: z"),
    "a missing required column": (b"t_s,x,y\n0,0,0\n1,1,1\n", "heading_deg"),
    "an unknown column": (b"t_s,x,y,heading_deg,battery_v\n0,0,0,0,28\n1,1,0,0,28\n", "line 1: battery_v"),
    "a column twice": (b"t_s,x,y,heading_deg,x\n0,0,0,0,0\n1,1,0,0,1\n", "line 1: x"),
    "decreasing time": (HEADER + "0,0,0,90,1\n0.2,0,0,90,1\n\n0.1,0,0,90,1\n", "line 5: t_s"),
    "a repeated time": (HEADER + "0,0,0,90,1\n0,0,0,90,1\n", "line 3: t_s"),
    "one row": (HEADER + "0,0,0,90,1\n", "t_s"),
    "not UTF-8": (HEADER.encode() + b"0,0,0,90,\xff\n", "line 2"),
}


@pytest.mark.parametrize("name", CSV_CORPUS)
def test_bad_csv_is_refused_naming_the_line(name):
    data, field = CSV_CORPUS[name]
    with pytest.raises(InputError) as err:
        read_csv(data.encode() if isinstance(data, str) else data)
    assert err.value.field == field, err.value


def test_every_bad_cell_is_listed_with_its_line():
    with pytest.raises(ImportRowsError) as err:
        read_csv(HEADER + "0,0,0,90,1\n0.1,a,0,90,1\n0.2,0,b,90,1\n0.3,0,0,90,c\n")
    assert [(r["line"], r["field"]) for r in err.value.rows] == [(3, "x"), (4, "y"), (5, "z")]


JSONL_CORPUS = {
    "empty": (b"", "file"),
    "a 64-deep line": (b'{"t_s": 0, "x": 0, "y": 0, "heading_deg": 0}\n' + b"[" * 64 + b"]" * 64 + b"\n", "line 2"),
    "a line that is not an object": (b'{"t_s": 0, "x": 0, "y": 0, "heading_deg": 0}\n[0, 1, 2, 3]\n', "line 2"),
    "a line that is not JSON": (b'{"t_s": 0, "x": 0, "y": 0, "heading_deg": 0}\n{"t_s": 1, \n', "line 2"),
    "a nested value": (b'{"t_s": 0, "x": {"v": 0}, "y": 0, "heading_deg": 0}\n', "line 1"),
    "a string for a number": (b'{"t_s": 0, "x": 0, "y": 0, "heading_deg": 0}\n{"t_s": 1, "x": "1", "y": 0, '
                              b'"heading_deg": 0}\n', "line 2: x"),
    "NaN": (b'{"t_s": 0, "x": 0, "y": 0, "heading_deg": 0}\n{"t_s": 1, "x": NaN, "y": 0, "heading_deg": 0}\n',
            "line 2"),
    "true for a number": (b'{"t_s": 0, "x": 0, "y": 0, "heading_deg": true}\n', "line 1: heading_deg"),
    "null for a required column": (b'{"t_s": 0, "x": 0, "y": null, "heading_deg": 0}\n', "line 1: y"),
    "a required column missing": (b'{"t_s": 0, "x": 0, "y": 0}\n', "line 1: heading_deg"),
    "an unknown column": (b'{"t_s": 0, "x": 0, "y": 0, "heading_deg": 0, "speed": 1}\n', "line 1: speed"),
    "decreasing time": (b'{"t_s": 5, "x": 0, "y": 0, "heading_deg": 0}\n\n{"t_s": 4, "x": 0, "y": 0, '
                        b'"heading_deg": 0}\n', "line 3: t_s"),
}


@pytest.mark.parametrize("name", JSONL_CORPUS)
def test_bad_jsonl_is_refused_naming_the_line(name):
    data, field = JSONL_CORPUS[name]
    with pytest.raises(InputError) as err:
        read_jsonl(data)
    assert err.value.field == field, err.value
    if name == "a 64-deep line":
        assert err.value.code == "too_deep"


def test_sizes_and_rows_are_capped_before_parsing():
    text = to_csv(from_columns(drive(30))).encode()
    with pytest.raises(InputError, match="over the limit of 100 bytes"):
        read_csv(text, max_bytes=100)
    with pytest.raises(InputError, match="over the limit of 20"):
        read_csv(text, max_rows=20)
    with pytest.raises(InputError, match="over 20"):
        read_jsonl(to_jsonl(from_columns(drive(30))).encode(), max_rows=20)
    with pytest.raises(InputError) as err:
        read(text, "rosbag2", max_bytes=100)
    assert err.value.field == "file"


def test_the_bag_options_are_refused_for_text_formats():
    with pytest.raises(InputError) as err:
        read(b"t_s,x,y,heading_deg\n0,0,0,0\n1,0,1,0\n", "csv", odometry_topic="/odom")
    assert err.value.field == "odometry_topic"
    assert isinstance(read(b"t_s,x,y,heading_deg\n0,0,0,0\n1,0,1,0\n", "csv"), Telemetry)
