"""wits.interchange: every export format reads back to what was written; bad files report every bad row."""
import csv
import io
import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import wits
from wits.errors import ImportRowsError, InputError
from wits.interchange import (hazards_csv, hazards_geojson, path_geojson, path_kml, plan_document, poses_csv,
                              read_csv, read_geojson, read_path_geojson, read_path_kml, read_plan_json, read_points,
                              read_poses_csv, waypoints_csv, waypoints_geojson)
from utm_dem import latitude_on_central_meridian, write_utm_dem

HAZARDS = [
    {"x": 10.0, "y": 12.5, "z": 0.25, "radius": 0.5, "comment": "boulder", "source": "manual"},
    {"x": 1 / 3, "y": 2e-7, "z": None, "radius": 1.25, "comment": 'a "quoted", two-line\ncomment', "source": "auto"},
    {"x": 39.9, "y": 0.1, "z": -3.0, "radius": 3.0, "comment": "dune — façade ✓", "source": "manual"},
]
WAYPOINTS = [{"x": 5.0, "y": 10.0}, {"x": 15.123456789012345, "y": 10.0}, {"x": 20.0, "y": 30.5}]
BOUNDS = (0.0, 0.0, 40.0, 40.0)


@pytest.fixture(scope="module")
def drive():
    """A straight drive east on flat ground past one hazard: position at s is (5 + s, 10)."""
    flat = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1)
    return wits.simulate(flat, "m2020", [(5, 10), (15, 10)], [wits.Hazard(x=10, y=12.5, radius=0.5)], step=0.1)


@pytest.fixture(scope="module")
def utm(tmp_path_factory):
    return wits.Terrain.open(write_utm_dem(tmp_path_factory.mktemp("utm") / "utm.tif"))


def test_hazards_and_waypoints_round_trip_through_csv():
    assert read_csv(hazards_csv(HAZARDS), "hazards", BOUNDS) == HAZARDS
    assert read_csv(waypoints_csv(WAYPOINTS).encode(), "waypoints", BOUNDS) == WAYPOINTS


def test_hazards_and_waypoints_round_trip_through_geojson_with_the_terrain_crs(utm):
    crs = utm.crs
    fc = hazards_geojson(HAZARDS, crs)
    assert fc["crs"] == {"type": "name", "properties": {"name": crs}}
    assert fc["features"][1]["properties"] == {"radius": 1.25, "z": None, "comment": HAZARDS[1]["comment"],
                                               "source": "auto"}
    assert read_geojson(json.dumps(fc), "hazards", BOUNDS, crs) == HAZARDS
    assert read_geojson(json.dumps(waypoints_geojson(WAYPOINTS, crs)), "waypoints", BOUNDS, crs) == WAYPOINTS
    assert "crs" not in hazards_geojson(HAZARDS)  # a terrain without a CRS: local metres, no member
    # Another tool's way of naming the same CRS is the same CRS; another CRS is refused.
    fc["crs"]["properties"]["name"] = "urn:ogc:def:crs:EPSG::32611"
    assert len(read_geojson(json.dumps(fc), "hazards", BOUNDS, crs)) == 3
    fc["crs"]["properties"]["name"] = "EPSG:4326"
    with pytest.raises(ImportRowsError) as err:
        read_geojson(json.dumps(fc), "hazards", BOUNDS, crs)
    assert err.value.rows[0]["field"] == "crs" and "reproject" in err.value.rows[0]["message"]


def test_waypoints_from_a_geojson_line_and_csv_columns_in_any_order():
    line = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": None, "geometry": {"type": "LineString", "coordinates": [[1, 2], [3, 4]]}},
        {"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [5, 6, 7]}}]}
    assert read_geojson(json.dumps(line), "waypoints") == [{"x": 1.0, "y": 2.0}, {"x": 3.0, "y": 4.0},
                                                           {"x": 5.0, "y": 6.0}]
    text = "\ufeffRadius, Y ,x,notes\r\n2,3,4,ignored\r\n"  # Excel's BOM, spaces, case, an extra column
    assert read_points(text.encode(), "hazards", "rocks.csv") == [
        {"x": 4.0, "y": 3.0, "z": None, "radius": 2.0, "comment": "", "source": "manual"}]


def test_a_plan_file_round_trips_with_a_preset_and_with_a_custom_rover():
    terrain = {"id": 4, "name": "Gale", "kind": "upload", "params": {"dem": "g.tif"}, "crs": None,
               "bounds": list(BOUNDS), "dem_sha256": "ab" * 32}
    settings = {"step": 0.1, "safe_distance": 2.0, "collision_distance": 0.5, "mode": "exact",
                "start_heading_deg": 45.0}
    custom = wits.rovers.get("osr").model_copy(update={"key": "my-osr", "name": "My OSR"})
    for rover in ("msl", custom):
        doc = plan_document("Sol 100", terrain, rover, settings, HAZARDS, WAYPOINTS, {"plan_id": 9})
        back = read_plan_json(json.dumps(doc), lambda terrain_id: {**terrain, "id": terrain_id})
        assert back.name == "Sol 100" and back.terrain.id == 4 and back.terrain.dem_sha256 == "ab" * 32
        assert back.settings.model_dump() == settings and back.source == {"plan_id": 9}
        assert [h.model_dump() for h in back.hazards] == HAZARDS
        assert [w.model_dump() for w in back.waypoints] == WAYPOINTS
        assert back.rover == rover if isinstance(rover, str) else back.rover.model_dump() == custom.model_dump()


def test_a_bad_plan_file_lists_every_problem_with_its_line():
    doc = plan_document("p", {"id": 4, "kind": "synthetic", "params": {"seed": 1}}, "nope", {"step": 0.1},
                        HAZARDS, WAYPOINTS)
    doc["hazards"][1]["radius"] = -2.0
    doc["hazards"][2]["colour"] = "red"
    doc["waypoints"][2]["x"] = 400.0
    doc["settings"]["step"] = 0
    text = json.dumps(doc, indent=2)
    lines = text.splitlines()

    def line_of(fragment, after=0):  # where the fragment is, found in the text, not by the reader
        return next(i + 1 for i, line in enumerate(lines) if i >= after and fragment in line)

    stored = {"id": 4, "kind": "synthetic", "params": {"seed": 2}, "bounds": list(BOUNDS), "crs": None}
    with pytest.raises(ImportRowsError) as err:
        read_plan_json(text, lambda _id: stored)
    rows = {r["field"]: r for r in err.value.rows}
    assert rows["rover"]["line"] == line_of('"rover": "nope"') and "unknown rover" in rows["rover"]["message"]
    assert rows["settings.step"]["line"] == line_of('"step": 0')
    assert rows["terrain.params"]["line"] == line_of('"params"') and "seed" in rows["terrain.params"]["message"]
    assert rows["hazards[1].radius"]["line"] == line_of('"radius": -2.0')
    assert rows["hazards[2].colour"]["line"] == line_of('"colour"')
    assert rows["waypoints[2].x"]["line"] == line_of('"x": 400.0') and "outside" in rows["waypoints[2].x"]["message"]
    assert len(err.value.rows) == 6 and err.value.field == "body"
    with pytest.raises(ImportRowsError) as err:
        read_plan_json('{"format": "wits-plan",\n "version": 1,\n "name": }')
    assert err.value.rows[0]["line"] == 3 and "not valid JSON" in err.value.rows[0]["message"]
    with pytest.raises(ImportRowsError, match="1 bad row") as err:
        read_plan_json(json.dumps({**doc, "version": 2}))
    assert "version 2" in err.value.rows[0]["message"]


def test_a_bad_csv_reports_each_bad_line_and_returns_nothing():
    text = ("x,y,z,radius,comment\n"       # 1
            "10,10,,1,fine\n"               # 2
            "10,10,,0,zero radius\n"        # 3
            "abc,10,,1,\n"                  # 4
            '10,10,,1,"a comment\n'         # 5  (a quoted comment over two lines)
            'on two lines"\n'               # 6
            "\n"                            # 7  blank: skipped
            "10,nan,,1,\n"                  # 8
            "10,10,1\n"                     # 9  too few values
            "99,10,,1,off the terrain\n"    # 10
            "10,10,,-1,\n")                 # 11
    with pytest.raises(ImportRowsError) as err:
        read_csv(text, "hazards", BOUNDS, what="rocks.csv")
    assert [(r["line"], r.get("field")) for r in err.value.rows] == [
        (3, "radius"), (4, "x"), (8, "y"), (9, None), (10, "x"), (11, "radius")]
    assert err.value.message.startswith("rocks.csv: 6 bad rows; nothing was imported")
    with pytest.raises(ImportRowsError) as err:
        read_csv("x,radius\n1,2\n", "hazards")
    assert err.value.rows == [{"line": 1, "message": "the header row must name the columns x, y, radius; missing "
                                                     "y (found x, radius)"}]
    with pytest.raises(ImportRowsError) as err:
        read_csv(b"x,y\n1,2\n3,\xff\n", "waypoints")
    assert err.value.rows[0]["line"] == 3 and "UTF-8" in err.value.rows[0]["message"]
    too_many = "x,y\n" + "1,1\n" * 10_001
    with pytest.raises(ImportRowsError, match="1 bad row") as err:
        read_csv(too_many, "waypoints")
    assert "more than 10,000 waypoints" in err.value.rows[0]["message"]


def test_bad_geojson_features_are_reported_with_their_index_and_line():
    fc = hazards_geojson(HAZARDS)
    fc["features"][0]["properties"]["radius"] = -7
    fc["features"][2]["geometry"] = {"type": "Polygon", "coordinates": []}
    fc["features"].append({"type": "Feature", "properties": {"radius": 1},
                           "geometry": {"type": "Point", "coordinates": [12.0, "north"]}})
    text = json.dumps(fc, indent=1)
    lines = text.splitlines()
    with pytest.raises(ImportRowsError) as err:
        read_geojson(text, "hazards", BOUNDS)
    rows = err.value.rows
    assert [r["feature"] for r in rows] == [0, 2, 3]
    assert rows[0]["line"] == next(i + 1 for i, s in enumerate(lines) if '"radius": -7' in s)
    assert rows[1]["line"] == next(i + 1 for i, s in enumerate(lines) if '"Polygon"' in s)
    assert rows[2]["field"] == "features[3].geometry.coordinates" and "y must be a number" in rows[2]["message"]
    with pytest.raises(ImportRowsError) as err:
        read_geojson('{"type": "Feature"}', "hazards")
    assert "FeatureCollection" in err.value.rows[0]["message"]


def _independent_columns(samples):
    """The simulation's columns as the CSV should hold them: wheel_z as six named columns."""
    wheels = ["left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear"]
    out = {}
    for name, column in samples.items():
        if name == "wheel_z":
            out.update({f"wheel_z_{w}": np.asarray(column)[:, k] for k, w in enumerate(wheels)})
        else:
            out[name] = np.asarray(column)
    return out


def test_the_poses_csv_holds_every_simulation_column(drive):
    text = poses_csv(drive.samples)
    rows = list(csv.reader(io.StringIO(text)))
    expected = _independent_columns(drive.samples)
    assert rows[0] == list(expected) and len(rows) == len(drive.samples) + 1
    table = dict(zip(rows[0], zip(*rows[1:])))
    for name, column in expected.items():
        if column.dtype.kind in "fi":
            values = np.array([float(v) if v else np.nan for v in table[name]])
            np.testing.assert_array_equal(values, column.astype(float), err_msg=name)  # exact: shortest repr
        else:
            assert list(table[name]) == column.astype(str).tolist(), name
    back = read_poses_csv(text.encode())
    np.testing.assert_array_equal(back["wheel_z"], drive.samples.wheel_z)
    np.testing.assert_array_equal(back["flags"], drive.samples.flags)
    assert back["hazard_class"].tolist() == drive.samples.hazard_class.tolist()


def test_the_path_geojson_spans_are_the_simulation_segments(drive):
    assert [c for _, _, c in drive.segments] == ["safe", "risky", "safe"]
    fc = path_geojson(drive.samples, drive.segments, name="drive")
    spans = read_path_geojson(json.dumps(fc))
    assert [(sp["start_s"], sp["end_s"], sp["class"]) for sp in spans] == [tuple(s) for s in drive.segments]
    for sp in spans:  # on this straight drive the point at s is (5 + s, 10)
        np.testing.assert_allclose(sp["coordinates"][[0, -1]], [[5 + sp["start_s"], 10], [5 + sp["end_s"], 10]],
                                   atol=1e-4)
        assert np.all(np.diff(sp["coordinates"][:, 0]) > 0)  # forward, no repeated points


def test_the_path_kml_has_a_placemark_per_span_in_longitude_and_latitude(utm):
    result = wits.simulate(utm, "m2020", [(500_000, 10), (500_000, 30)], [wits.Hazard(x=500_000, y=20, radius=0.5)],
                           step=0.1)
    kml = path_kml(result.samples, result.segments, utm.crs, name="north")
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    marks = ET.fromstring(kml).findall(".//k:Placemark", ns)
    assert len(marks) == len(result.segments) == 5
    for mark, (a, b, cls) in zip(marks, result.segments):
        data = {d.get("name"): d.findtext("k:value", namespaces=ns) for d in mark.iterfind(".//k:Data", ns)}
        assert data == {"class": cls, "start_s": str(a), "end_s": str(b)}
        assert mark.findtext("k:styleUrl", namespaces=ns) == f"#{cls}"
        lonlat = np.array([p.split(",") for p in mark.findtext(".//k:coordinates", namespaces=ns).split()], float)
        # Due north along the central meridian from northing 10 + s: longitude -117, latitude by hand.
        np.testing.assert_allclose(lonlat[:, 0], -117.0, atol=1e-9)
        np.testing.assert_allclose(lonlat[[0, -1], 1], latitude_on_central_meridian([10 + a, 10 + b]), atol=2e-9)
    back = read_path_kml(kml, utm.crs)
    np.testing.assert_allclose(back[0]["coordinates"][0], [500_000, 10], atol=1e-3)
    flat = wits.Terrain.from_array(np.zeros((50, 50)), cell_size=0.5)
    with pytest.raises(InputError, match="the terrain has no CRS: KML needs geographic coordinates"):
        path_kml(result.samples, result.segments, flat.crs)


def test_the_kml_longitudes_match_gdal_away_from_the_central_meridian(utm):
    from rasterio.warp import transform

    result = wits.simulate(utm, "m2020", [(499_990, 5), (500_015, 35)], step=0.5)
    kml = path_kml(result.samples, result.segments, utm.crs)
    text = ET.fromstring(kml).find(".//{http://www.opengis.net/kml/2.2}coordinates").text
    lonlat = np.array([p.split(",") for p in text.split()], float)
    lon, lat = transform("EPSG:32611", "EPSG:4326", [499_990, 500_015], [5, 35])
    np.testing.assert_allclose(lonlat[[0, -1]], np.column_stack([lon, lat]), atol=2e-9)


def test_a_mars_kml_is_in_degrees_on_the_mars_2000_sphere():
    from shared import DATA, need

    gale = wits.Terrain.open(need(DATA / "gale" / "gale_dem_1m.tif"))  # equidistant cylindrical, lon_0 = 0
    x0, y0, x1, y1 = gale.bounds
    ends = [(x0 + 30, y0 + 30), (x1 - 30, y1 - 30)]
    result = wits.simulate(gale, "m2020", ends, step=1.0)
    text = ET.fromstring(path_kml(result.samples, result.segments, gale.crs)).find(
        ".//{http://www.opengis.net/kml/2.2}coordinates").text
    lonlat = np.array([p.split(",") for p in text.split()], float)
    radius = 3_396_190.0  # the Mars 2000 sphere: on this projection lon = x / R, lat = y / R
    np.testing.assert_allclose(lonlat[[0, -1]], np.degrees(np.array(ends) / radius), atol=2e-9)
    assert 137.3 < lonlat[0, 0] < 137.4 and -4.7 < lonlat[0, 1] < -4.6  # Gale crater
