"""GDAL's block cache: big enough while terrains are prepared, bounded for a whole wits process.

rasterio hands an integer GDAL_CACHEMAX to GDAL as bytes, so a bare ``512`` meant a 512-byte cache
(no cache: preparing a 4096² DEM took 20.5 s instead of 12.5 s); and GDAL's default, 5 % of the
machine's memory, would let a server's tile reads grow it by 1.2 GB on this machine.
"""
import subprocess
import sys

import numpy as np
import pytest

import wits
from wits.errors import InputError
from wits.terrain import prepare
from wits.terrain.sources import gdal_cache_mb
from wits.terrain.vsi import _gdal


def cache_max_bytes() -> int:
    import ctypes

    lib = _gdal()
    lib.GDALGetCacheMax64.restype = ctypes.c_int64
    return lib.GDALGetCacheMax64()


def test_preparation_runs_with_a_real_block_cache(tmp_path):
    terrain = wits.Terrain.from_array(np.zeros((300, 300)), cell_size=1.0)
    seen = []
    prepare.prepare_terrain(terrain, tmp_path / "out", progress=lambda f: seen.append(cache_max_bytes()))
    assert seen and min(seen) >= 64 << 20, f"GDAL's block cache while preparing: {min(seen)} bytes"


def test_a_wits_process_bounds_gdals_block_cache():
    code = ("import ctypes; from wits.terrain.sources import configure_gdal; from wits.terrain.vsi import _gdal; "
            "configure_gdal({'WITS_GDAL_CACHE_MB': '96'}); lib = _gdal(); "
            "lib.GDALGetCacheMax64.restype = ctypes.c_int64; print(lib.GDALGetCacheMax64())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert int(out) == 96 << 20


def test_a_bad_cache_size_names_its_variable():
    for bad in ("lots", "0", "1e9", "-5"):
        with pytest.raises(InputError) as err:
            gdal_cache_mb({"WITS_GDAL_CACHE_MB": bad})
        assert err.value.field == "WITS_GDAL_CACHE_MB"
