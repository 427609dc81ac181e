"""The ``wits terrain`` command line: ``info`` as a real process, the other cases through the same
``wits.cli.main`` in this process (tests/cli_run.py)."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import wits

from cli_run import run_wits
from shared import DATA, need


def wits_cli(*args, process: bool = False):
    if not process:
        return run_wits(*args)
    return subprocess.run([sys.executable, "-m", "wits.cli", *args], capture_output=True, text=True, timeout=120)


@pytest.fixture
def gale():
    return need(DATA / "formats" / "gale_dem_isis3.cub")


def test_info_prints_the_metadata(gale):
    run = wits_cli("terrain", "info", str(gale), process=True)
    assert run.returncode == 0, run.stderr
    assert "Mars" in run.stdout and "348 x 337 cells of 1 x 1 m" in run.stdout and "100.00 %" in run.stdout
    info = json.loads(wits_cli("terrain", "info", str(gale), "--json").stdout)
    t = wits.Terrain.open(gale)
    assert info["shape"] == [337, 348] and info["z_range"] == list(t.z_range) and info["body"] == "Mars"


def test_convert_writes_a_tiled_compressed_cog_with_the_same_heights(gale, tmp_path):
    import rasterio

    out = tmp_path / "gale_cog.tif"
    run = wits_cli("terrain", "convert", str(gale), str(out))
    assert run.returncode == 0, run.stderr
    with rasterio.open(out) as ds:
        assert ds.profile["tiled"] and ds.profile["compress"] == "deflate"
        assert ds.block_shapes[0] == (512, 512)
        assert ds.crs is not None and "Mars" in ds.crs.to_wkt()
    src, cog = wits.Terrain.open(gale), wits.Terrain.open(out)
    assert np.array_equal(src.z, cog.z, equal_nan=True) and src.bounds == cog.bounds
    assert not list(tmp_path.glob(".*")), "no staging files left behind"


def test_a_bigger_raster_gets_overviews(tmp_path):
    import rasterio

    t = wits.Terrain.synthetic(seed=3, size_m=204.8, cell_size=0.1)
    src = tmp_path / "big.tif"
    wits.terrain.export.write_cog(t, src)
    with rasterio.open(src) as ds:
        assert len(ds.overviews(1)) >= 2


@pytest.mark.parametrize("content", [b"", b"not a raster at all", b"II*\x00" + bytes(100)])
def test_bad_files_exit_3_with_a_message_and_no_traceback(tmp_path, content):
    bad = tmp_path / "bad.tif"
    bad.write_bytes(content)
    for args in (("terrain", "info", str(bad)), ("terrain", "convert", str(bad), str(tmp_path / "o.tif"))):
        run = wits_cli(*args)
        assert run.returncode == 3
        assert run.stderr.startswith("wits: ") and "Traceback" not in run.stderr
    assert not (tmp_path / "o.tif").exists()


def test_missing_file_and_unwritable_output(tmp_path, gale):
    assert wits_cli("terrain", "info", str(tmp_path / "nope.tif")).returncode == 3
    run = wits_cli("terrain", "convert", str(gale), str(tmp_path / "no" / "such" / "dir.tif"))
    assert run.returncode == 3 and "Traceback" not in run.stderr
