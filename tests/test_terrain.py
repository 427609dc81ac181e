"""Terrain grid conventions (docs/design.md §3): GDAL geotransform, cell-centre bilinear, NaN off terrain."""
import math

import numpy as np
import pytest

import wits


def test_bounds_and_cell_centres_follow_gdal():
    z = np.arange(12, dtype=float).reshape(3, 4)  # row 0 north
    t = wits.Terrain.from_array(z, cell_size=2.0, origin=(100.0, 50.0))
    assert t.bounds == (100.0, 44.0, 108.0, 50.0)
    assert t.shape == (3, 4) and t.cell_size == 2.0
    # Cell (row 0, col 0) centre is one half cell in from the top-left corner.
    assert float(t.height(101.0, 49.0)) == 0.0
    assert float(t.height(107.0, 45.0)) == 11.0
    # Halfway between the centres of cells (0, 0) and (0, 1) and of rows 0 and 1.
    assert float(t.height(102.0, 49.0)) == 0.5
    assert float(t.height(101.0, 48.0)) == 2.0
    assert float(t.height(102.0, 48.0)) == pytest.approx((0 + 1 + 4 + 5) / 4)


def test_heights_between_edge_and_first_centre_hold_the_edge_value():
    t = wits.Terrain.from_array([[1.0, 3.0]], cell_size=1.0, origin=(0.0, 1.0))
    assert t.height([0.0, 0.25, 0.5, 1.5, 2.0], 0.5).tolist() == [1.0, 1.0, 1.0, 3.0, 3.0]


def test_outside_and_nodata_are_nan_never_zero():
    z = np.ones((4, 4))
    z[1, 1] = -9999.0
    t = wits.Terrain.from_array(z, cell_size=1.0, nodata=-9999.0)
    assert np.isnan(t.height([-0.01, 4.01, 2.0, np.nan], [2.0, 2.0, 4.5, 2.0])).all()
    assert np.isnan(t.height(1.5, 2.5))          # centre of the nodata cell
    assert np.isnan(t.height(1.9, 2.5))          # blends the nodata cell
    assert float(t.height(3.5, 0.5)) == 1.0      # far from it
    assert t.valid_fraction == pytest.approx(15 / 16)


def test_height_is_vectorised_over_any_shape():
    t = wits.Terrain.synthetic(seed=2, size_m=20.0, cell_size=0.1)
    x = np.random.default_rng(0).uniform(0, 20, (5, 7))
    y = np.random.default_rng(1).uniform(0, 20, (5, 7))
    h = t.height(x, y)
    assert h.shape == (5, 7)
    assert np.array_equal(h[2], t.height(x[2], y[2]))
    assert float(t.height(x[1, 3], y[1, 3])) == h[1, 3]


def test_slope_and_normal_on_a_plane():
    c = (np.arange(100) + 0.5) * 0.1
    X, Y = np.meshgrid(c, 10 - c)
    t = wits.Terrain.from_array(0.2 * X - 0.1 * Y, cell_size=0.1)
    assert float(t.slope(5.0, 5.0)) == pytest.approx(math.degrees(math.atan(math.hypot(0.2, 0.1))))
    n = t.normal(5.0, 5.0)
    np.testing.assert_allclose(n, np.array([-0.2, 0.1, 1.0]) / math.sqrt(1.05), atol=1e-6)


def test_local_max_sees_a_single_spike():
    z = np.zeros((20, 20))
    z[10, 10] = 2.0
    z[0, 0] = np.nan
    t = wits.Terrain.from_array(z, cell_size=1.0)
    m = t.local_max(5)
    assert m[8:13, 8:13].min() == 2.0 and m[7, 7] == 0.0 and m[14, 10] == 0.0
    assert m is t.local_max(5)  # cached


def test_synthetic_terrain_is_the_deterministic_default():
    a = wits.Terrain.synthetic(seed=5, size_m=30.0, cell_size=0.1)
    b = wits.Terrain.synthetic(seed=5, size_m=30.0, cell_size=0.1)
    assert np.array_equal(a.z, b.z) and a.bounds == (0.0, 0.0, 30.0, 30.0)
    assert len(a.features.rocks) > 0


def test_overhead_view_is_synthesized_without_an_ortho_and_capped_by_the_pyramid():
    t = wits.Terrain.synthetic(seed=4, size_m=60.0, cell_size=0.1)
    full = t.overhead_image()
    assert full.shape == (600, 600, 4) and full.dtype == np.uint8 and (full[..., 3] == 255).all()
    small = t.overhead_image(max_size=200)
    assert max(small.shape[:2]) <= 200 and small.shape[0] == t.pyramid().shape_of(2)[0]
    assert t.overhead_image() is full  # cached


def test_open_with_an_ortho_drapes_it_and_refuses_a_bad_one(tmp_path):
    from shared import DATA, need

    shared = need(DATA / "gale")
    t = wits.Terrain.open(shared / "gale_dem_1m.tif", ortho=shared / "gale_ortho_0.5m.tif")
    image = t.overhead_image()
    assert image.shape == (674, 696, 4)  # the ortho's own 0.5 m over the DEM's extent
    assert 0.05 < (image[..., 3] == 0).mean() < 0.15  # its uncovered edges stay transparent
    bad = tmp_path / "ortho.tif"
    bad.write_text("not an image")
    with pytest.raises(wits.TerrainError) as err:
        wits.Terrain.open(shared / "gale_dem_1m.tif", ortho=bad)
    assert err.value.field == "ortho"


def test_memory_mapped_dem_solves_crop_by_crop_exactly_as_in_memory(tmp_path):
    from wits.terrain.export import write_cog

    source = wits.Terrain.synthetic(seed=9, size_m=153.6, cell_size=0.1)  # 1536² cells: real crops
    path = write_cog(source, tmp_path / "dem.tif")
    mapped = wits.Terrain.open(path, memory_map=True, cache_dir=tmp_path / "cache")
    assert not mapped.in_memory
    rover = wits.rovers.get("m2020")
    # ~300,000 samples: two runs of poses, each solved on its own crop of the DEM.
    waypoints = [(10.0, 10.0), (60.0, 20.0), (70.0, 60.0)]
    for mode in ("small_angle", "exact"):
        a = wits.simulate(source, rover, waypoints, step=0.0003, mode=mode)
        b = wits.simulate(mapped, rover, waypoints, step=0.0003, mode=mode)
        for name, col in a.samples.items():
            if np.asarray(col).dtype.kind == "f":  # a crop's shifted origin changes the last bits only,
                tol = 1e-9 if mode == "small_angle" else 1e-6  # which Newton carries to its tolerance
                np.testing.assert_allclose(b.samples[name], col, rtol=0, atol=tol, err_msg=f"{mode} {name}")
            else:
                assert np.array_equal(col, b.samples[name]), (mode, name)
    crops = mapped._derived.get("crops", {})
    assert len(crops) >= 2 and all(c.shape[0] < 1536 and c.shape[1] < 1536 for c in crops.values())


def test_pyramid_of_a_mapped_dem_matches_the_in_memory_one(tmp_path):
    from wits.terrain.export import write_cog

    source = wits.Terrain.synthetic(seed=2, size_m=51.2, cell_size=0.1)
    mapped = wits.Terrain.open(write_cog(source, tmp_path / "d.tif"), memory_map=True, cache_dir=tmp_path)
    a, b = source.pyramid(), mapped.pyramid()
    assert a.n_levels == b.n_levels == 2
    assert np.array_equal(a.coarsest(), b.coarsest(), equal_nan=True)
    assert np.array_equal(a.tile(0, 1, 1), b.tile(0, 1, 1), equal_nan=True)
