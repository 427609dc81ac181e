"""A HiRISE-class test set for the mission-scale benchmark, generated once and kept between runs.

- ``dem.tif``: 8192 × 16384 cells at 1 m (8.2 × 16.4 km, 1.3·10⁸ cells) in a Mars equirectangular
  CRS (IAU_2015:49910), float32, tiled and DEFLATE-compressed, NaN nodata: rolling plains (sum of
  smoothed noise octaves), ~1,500 craters (bowl and raised rim, 10-400 m across) and ~200,000 rocks
  (Gaussian bumps 0.2-1.5 m high).
- ``ortho.tif``: 32768 × 65536 pixels at 0.25 m (2.1·10⁹ pixels), 8-bit grey like a HiRISE RED
  ortho, a JPEG-compressed COG with internal overviews: the DEM's hillshade, 4× upsampled
  bilinearly, with albedo noise at the ortho's own resolution and bright rocks.

Every array is made in row blocks, so the generator never holds more than a few hundred MB.
Written to ``.part`` names and renamed, and a ``done`` file marks a complete set.

Run alone: ``python benchmarks/mission_data.py [folder]`` (default ``$WITS_BENCH_DATA`` or
``~/.cache/wits/bench-mission``).
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

ROWS, COLS, CELL = 16384, 8192, 1.0      # the DEM: north-south 16.4 km, east-west 8.2 km
UP = 4                                   # ortho pixels per DEM cell, per axis (0.25 m)
ORIGIN = (1_000_000.0, -250_000.0)       # west, north in the Mars CRS (near Gale's longitude band)
CRS = "IAU_2015:49910"
BLOCK = 1024                             # DEM rows per generated block


def folder_from_env() -> Path:
    return Path(os.environ.get("WITS_BENCH_DATA") or Path.home() / ".cache" / "wits" / "bench-mission")


def ensure(folder: Path | None = None, log=print) -> Path:
    """The folder holding a complete test set, generating what is missing."""
    folder = Path(folder or folder_from_env())
    folder.mkdir(parents=True, exist_ok=True)
    if not (folder / "done").exists():
        t0 = time.perf_counter()
        if not (folder / "dem.tif").exists():
            _write_dem(folder / "dem.tif", log)
        if not (folder / "ortho.tif").exists():
            _write_ortho(folder / "dem.tif", folder / "ortho.tif", log)
        (folder / "done").write_text(f"generated in {time.perf_counter() - t0:.0f} s\n")
    return folder


def _transform(cell):
    from rasterio.transform import from_origin

    return from_origin(ORIGIN[0], ORIGIN[1], cell, cell)


def _plains(rng) -> np.ndarray:
    """Rolling plains: noise octaves from 1 km to 16 m wavelength, upsampled bilinearly."""
    from scipy.ndimage import zoom

    z = np.zeros((ROWS, COLS), np.float32)
    for step, amp in ((1024, 40.0), (256, 12.0), (64, 3.0), (16, 0.6)):
        coarse = rng.standard_normal((ROWS // step + 2, COLS // step + 2)).astype(np.float32) * amp
        for r0 in range(0, ROWS, 4096):  # zoom in bands so the temporary stays small
            band = coarse[r0 // step:(r0 + 4096) // step + 2]
            fine = zoom(band, step, order=1, prefilter=False, grid_mode=True, mode="nearest")
            z[r0:r0 + 4096] += fine[:min(4096, ROWS - r0), :COLS]
    return z


def _craters(z: np.ndarray, rng, n=1500) -> None:
    """Bowls with raised rims (depth 0.2 D, rim 0.04 D), sizes from a power law (many small ones)."""
    diam = np.clip(10.0 * (1 - rng.random(n)) ** -0.9, 10, 400)
    rows, cols = rng.integers(0, ROWS, n), rng.integers(0, COLS, n)
    for d, r, c in zip(diam, rows, cols):
        h = int(d * 1.5 / CELL) + 1
        r0, r1, c0, c1 = max(r - h, 0), min(r + h, ROWS), max(c - h, 0), min(c + h, COLS)
        yy, xx = np.mgrid[r0:r1, c0:c1]
        q = np.hypot(yy - r, xx - c) * CELL / (d / 2)  # 1 at the rim
        bowl = np.where(q < 1, 0.2 * d * (q ** 2 - 1) + 0.04 * d, 0.04 * d * np.exp(-((q - 1) / 0.3) ** 2))
        z[r0:r1, c0:c1] += bowl.astype(np.float32)


def _rocks(z: np.ndarray, rng, n=200_000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rocks as 5×5-cell Gaussian bumps added at once (vectorised scatter, not a loop of rocks)."""
    rows, cols = rng.integers(3, ROWS - 3, n), rng.integers(3, COLS - 3, n)
    height = (0.2 + 1.3 * rng.random(n) ** 3).astype(np.float32)
    dy, dx = np.mgrid[-2:3, -2:3]
    kernel = np.exp(-(dx ** 2 + dy ** 2) / 1.5).astype(np.float32)
    for (ky, kx), w in zip(zip(dy.ravel(), dx.ravel()), kernel.ravel()):
        np.add.at(z, (rows + ky, cols + kx), height * w)
    return rows, cols, height


def _write_dem(path: Path, log) -> None:
    import rasterio

    t0 = time.perf_counter()
    rng = np.random.default_rng(11)
    z = _plains(rng)
    _craters(z, rng)
    rows, cols, _ = _rocks(z, rng)
    np.save(path.with_name("rocks.npy"), np.stack([rows, cols]))
    profile = dict(driver="GTiff", width=COLS, height=ROWS, count=1, dtype="float32", crs=CRS,
                   transform=_transform(CELL), nodata=float("nan"), tiled=True, blockxsize=512,
                   blockysize=512, compress="deflate", predictor=3, BIGTIFF="IF_SAFER")
    part = path.with_suffix(".part.tif")
    with rasterio.Env(GDAL_NUM_THREADS="ALL_CPUS"), rasterio.open(part, "w", **profile) as dst:
        for r0 in range(0, ROWS, BLOCK):
            dst.write(z[r0:r0 + BLOCK], 1, window=((r0, min(r0 + BLOCK, ROWS)), (0, COLS)))
    part.rename(path)
    log(f"  generated {path.name}: {COLS} x {ROWS} cells in {time.perf_counter() - t0:.0f} s")


def _shade(z: np.ndarray) -> np.ndarray:
    """Lambertian hillshade, sun from the north-west at 35° (as the synthesized overhead view)."""
    gy, gx = np.gradient(z.astype(np.float32), CELL)
    az, alt = np.radians(315.0), np.radians(35.0)
    lx, ly, lz = np.sin(az) * np.cos(alt), np.cos(az) * np.cos(alt), np.sin(alt)
    # Row 0 is north, so d/dy (north) is -d/drow.
    return np.clip((-gx * lx + gy * ly + lz) / np.sqrt(gx * gx + gy * gy + 1), 0, 1)


def _write_ortho(dem: Path, path: Path, log) -> None:
    import rasterio
    import rasterio.shutil
    from scipy.ndimage import zoom

    t0 = time.perf_counter()
    rng = np.random.default_rng(12)
    plain = path.with_name("ortho-source.part.tif")  # a tiled uncompressed image, then one COG copy
    profile = dict(driver="GTiff", width=COLS * UP, height=ROWS * UP, count=1, dtype="uint8", crs=CRS,
                   transform=_transform(CELL / UP), tiled=True, blockxsize=512, blockysize=512,
                   BIGTIFF="YES")
    with rasterio.open(dem) as src, rasterio.open(plain, "w", **profile) as dst:
        for r0 in range(0, ROWS, 256):
            r1 = min(r0 + 256, ROWS)
            h0, h1 = max(r0 - 1, 0), min(r1 + 1, ROWS)  # one row of halo for the gradient
            z = src.read(1, window=((h0, h1), (0, COLS)))
            # Upsampled with its halo, then cropped: bands join without a seam.
            fine = zoom(_shade(z), UP, order=1, prefilter=False, grid_mode=True, mode="nearest")
            fine = fine[(r0 - h0) * UP:(r1 - h0) * UP]
            grey = 40 + 170 * fine + rng.normal(0, 6, fine.shape)
            dst.write(np.clip(grey, 1, 255).astype(np.uint8), 1,
                      window=((r0 * UP, r1 * UP), (0, COLS * UP)))
    log(f"  generated the ortho pixels in {time.perf_counter() - t0:.0f} s")
    t1 = time.perf_counter()
    part = path.with_suffix(".part.tif")
    with rasterio.Env(GDAL_NUM_THREADS="ALL_CPUS", GDAL_CACHEMAX=512 << 20):
        rasterio.shutil.copy(plain, part, driver="COG", COMPRESS="JPEG", QUALITY=85, BLOCKSIZE=512,
                             BIGTIFF="YES", OVERVIEW_RESAMPLING="AVERAGE")
    plain.unlink()
    part.rename(path)
    log(f"  wrote {path.name}: {COLS * UP} x {ROWS * UP} px JPEG COG in {time.perf_counter() - t1:.0f} s")


if __name__ == "__main__":
    print(ensure(Path(sys.argv[1]) if len(sys.argv) > 1 else None))
