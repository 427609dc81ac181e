"""Opening rasters that come from outside (uploads, registered files, S3) without trusting their bytes.

GDAL follows whatever a file says: a VRT (whatever its name) reads any path or URL, a PDS3 ``^IMAGE``,
ISIS3 ``^Core`` or PDS4 ``file_name`` names a data file anywhere, and a header may claim 10^12 pixels.
:func:`open_raster` is the one door for such content (docs/terrain.md "What wits opens"):

- the driver is chosen from the file's first bytes, never its name, among the few a role needs
  (:data:`DRIVERS`), and GDAL is told to use only it, so XML/VRT and every other format are refused;
- every file a label names must resolve inside the label's own folder (no absolute path, no URL, no
  ``/vsi…``, no ``..`` or symlink leading out) and be data, not another label or XML; checked on the
  bytes before GDAL parses the label, then again on ``ds.files`` after the open;
- while opening, GDAL reaches no network file but the one being opened (``CPL_VSIL_CURL_ALLOWED_FILENAME``),
  lists no folder, runs no VRT Python;
- the size is checked from the header before a pixel is read (:func:`check_size`).
"""
from __future__ import annotations

import os
import re
from pathlib import Path, PurePosixPath

from ..errors import InputError, TerrainError

DRIVERS = {"dem": ("GTiff", "PDS", "PDS4", "ISIS3"), "ortho": ("GTiff", "JP2OpenJPEG", "PNG", "JPEG")}
LIMIT_VARS = {"dem": "WITS_MAX_DEM_CELLS", "ortho": "WITS_MAX_ORTHO_PIXELS"}
DEFAULT_LIMITS = {"dem": 2_000_000_000, "ortho": 4_000_000_000}  # 8 GB of float32 cache; 12 GB of RGB
FLAT_DRIVERS, FLAT_MAX_PIXELS = ("PNG", "JPEG"), 8192 * 8192  # no tiles, no overviews: decoded whole
MAX_BLOCK_BYTES = 1 << 28   # one GDAL block (a tile, a strip) of one band: what a single read allocates
MAX_BANDS = 64
HEAD_BYTES, LABEL_BYTES = 4096, 4 << 20
_MAGIC = ((b"II*\0", "GTiff"), (b"MM\0*", "GTiff"), (b"II+\0", "GTiff"), (b"MM\0+", "GTiff"),
          (b"\0\0\0\x0cjP  \r\n\x87\n", "JP2OpenJPEG"), (b"\xffO\xffQ", "JP2OpenJPEG"),
          (b"\x89PNG\r\n\x1a\n", "PNG"), (b"\xff\xd8\xff", "JPEG"))
_POINTER = re.compile(rb"\^\s*[A-Za-z_][\w]*\s*=\s*(\(?)\s*(\"[^\"]*\"|'[^']*'|[^\s,()]+)", re.I)
_FILE_NAME = re.compile(rb"\bFILE_NAME\s*=\s*(\"[^\"]*\"|'[^']*'|[^\s,()]+)", re.I)
_END = re.compile(rb"^[ \t]*END[ \t]*\r?$", re.I | re.M)
_NAMES = {"GTiff": "GeoTIFF", "PDS": "PDS3", "PDS4": "PDS4", "ISIS3": "ISIS3", "JP2OpenJPEG": "JPEG 2000",
          "PNG": "PNG", "JPEG": "JPEG"}


def open_raster(path, role: str, *, field: str = "path", name: str | None = None):
    """Open an outside raster for reading, refusing what GDAL must not be let to follow or allocate.

    Parameters
    ----------
    path : str or path
        A local file, or ``/vsis3/bucket/key`` (``/vsimem/`` too) opened under the caller's ``rasterio.Env``.
    role : {"dem", "ortho"}
        Chooses the allowed drivers (:data:`DRIVERS`) and the size limit (:func:`max_pixels`).
    field, name : str
        The input's field and the file name shown in errors.

    Returns
    -------
    rasterio.io.DatasetReader
        Open, already checked by :func:`check_size`; the caller closes it (``with open_raster(...) as ds``).

    Raises
    ------
    TerrainError
        Naming the file (``field``): a format not allowed for the role (VRT, XML, ...), a label naming a
        file outside its folder or through a URL or ``/vsi…``, a size over the limits, or GDAL's refusal.

    Examples
    --------
    >>> from rasterio.io import MemoryFile
    >>> with MemoryFile(b'<VRTDataset rasterXSize="1" rasterYSize="1"/>', filename="dem.tif") as f:
    ...     open_raster(f.name, "dem", field="dem")
    Traceback (most recent call last):
    ...
    wits.terrain.untrusted.UnreadableFormat: dem: dem.tif: not a raster wits can read (its content is XML, ...)
    """
    import rasterio
    from rasterio.errors import RasterioError

    path = os.fspath(path)
    name = name or PurePosixPath(path).name
    virtual = path.startswith("/vsi")
    if virtual and not path.startswith(("/vsis3/", "/vsimem/")):
        raise TerrainError(f"{name}: only local files and s3:// objects are read", field=field)
    if not virtual and not os.path.isfile(path):
        raise TerrainError(f"{name}: no such file", field=field)
    head = _head(path, HEAD_BYTES, virtual)
    driver = sniff(head)
    if driver in ("PDS", "ISIS3", "PDS4") or driver is None and _is_xml(head):
        head = _head(path, LABEL_BYTES, virtual)  # the whole label: every file it names is checked
        driver = sniff(head)
    if driver not in DRIVERS[role]:
        raise UnreadableFormat(_refusal(name, role, head, driver), field=field)
    folder = None if virtual else Path(path).resolve().parent
    for target in references(head, driver, name, field):
        _check_target(target, folder, path, name, field)
    options = {"GDAL_DISABLE_READDIR_ON_OPEN": "EMPTY_DIR" if virtual else "TRUE",
               # No /vsicurl/, /vsis3/, ... but the file itself: a label cannot make GDAL send a request.
               "CPL_VSIL_CURL_ALLOWED_FILENAME": path if virtual else "/vsicurl/wits-network-off",
               "GDAL_VRT_ENABLE_PYTHON": "NO", "CPL_DEBUG": False}
    if not virtual:
        _check_sidecars(Path(path), name, field)
    try:
        with rasterio.Env(**options):
            ds = rasterio.open(path, driver=driver)
    except (RasterioError, OSError, ValueError) as exc:
        text = re.sub(r"\s+", " ", str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__)
        raise TerrainError(f"{name}: not a raster wits can read ({text.replace(path, name)[:200]})",
                           field=field) from None
    try:
        for used in ds.files:
            if used != path and (virtual or not _inside(Path(used), folder)):
                raise TerrainError(f"{name}: its label names a file outside its folder", field=field)
        check_size(ds, role, name, field)
    except BaseException:
        ds.close()
        raise
    return ds


class UnreadableFormat(TerrainError):
    """A file whose bytes are none of the formats its role allows (XML and VRT among them)."""


def sniff(head: bytes) -> str | None:
    """The one GDAL driver that may read these first bytes, or None (XML, VRT, anything else).

    Examples
    --------
    >>> sniff(b"II*\\0...."), sniff(b"PDS_VERSION_ID = PDS3"), sniff(b" <VRTDataset>"), sniff(b"\\x89PNG\\r\\n\\x1a\\n")
    ('GTiff', 'PDS', None, 'PNG')
    """
    for magic, driver in _MAGIC:
        if head.startswith(magic):
            return driver
    start = head[:HEAD_BYTES].lstrip(b"\xef\xbb\xbf \t\r\n")
    if _is_xml(head):
        return "PDS4" if b"Product_Observational" in head and b"pds.nasa.gov/pds4" in head else None
    if b"IsisCube" in start:
        return "ISIS3"
    if b"PDS_VERSION_ID" in start or b"ODL_VERSION_ID" in start:
        return "PDS"
    return None


def references(head: bytes, driver: str, name: str = "", field: str = "path") -> list[str]:
    """The file names a PDS3/ISIS3 (``^POINTER``, ``FILE_NAME``) or PDS4 (``file_name``) label names.

    Examples
    --------
    >>> references(b'PDS_VERSION_ID = PDS3\\n^IMAGE = ("dem.img", 3)\\n^TABLE = 12\\nEND\\n', "PDS")
    ['dem.img']
    """
    if driver == "PDS4":
        return _pds4_names(head, name, field)
    if driver not in ("PDS", "ISIS3"):
        return []
    end = _END.search(head)
    if end is None and len(head) >= LABEL_BYTES:
        raise TerrainError(f"{name}: its label is longer than {LABEL_BYTES >> 20} MB", field=field)
    label = head[: end.start()] if end else head
    found = [m.group(2) for m in _POINTER.finditer(label)] + [m.group(1) for m in _FILE_NAME.finditer(label)]
    names = [v.strip(b"\"'").decode("latin-1") for v in found]
    return [n for n in names if not re.fullmatch(r"\d+", n.strip())]  # a number: a record/byte in this file


def _pds4_names(head: bytes, name: str, field: str) -> list[str]:
    import xml.etree.ElementTree as ET

    if len(head) >= LABEL_BYTES:
        raise TerrainError(f"{name}: its label is longer than {LABEL_BYTES >> 20} MB", field=field)
    if b"<!DOCTYPE" in head or b"<!ENTITY" in head:
        raise TerrainError(f"{name}: a PDS4 label with a DOCTYPE or entities is not read", field=field)
    try:
        root = ET.fromstring(head)
    except ET.ParseError as exc:
        raise TerrainError(f"{name}: not a raster wits can read (its PDS4 label is not XML: {exc})",
                           field=field) from None
    return [(e.text or "").strip() for e in root.iter() if str(e.tag).rpartition("}")[2] == "file_name"]


def _check_target(target: str, folder: Path | None, path: str, name: str, field: str) -> None:
    """Refuse a label's data file outside the label's folder, through a URL or /vsi, or not plain data."""
    bad = (not target.strip() or "\0" in target or "://" in target or target.lower().startswith(("/vsi", "vsi"))
           or target.startswith(("/", "\\")) or re.match(r"[A-Za-z]:", target) is not None)
    if folder is None and not bad and target.replace("\\", "/") == PurePosixPath(path).name:
        return  # an attached label naming its own object
    if bad or folder is None:
        raise TerrainError(f"{name}: its label names {target[:80]!r}, outside its own folder; a label's data "
                           "file must sit beside it", field=field)
    base = PurePosixPath(target.replace("\\", "/"))
    variants = {base, base.with_name(base.name.lower()), base.with_name(base.name.upper())}  # GDAL tries cases
    for v in variants:
        candidate = folder / v
        if not os.path.lexists(candidate):
            continue
        if not _inside(candidate, folder):
            raise TerrainError(f"{name}: its label names {target[:80]!r}, outside its own folder", field=field)
        real = candidate.resolve()
        if real.is_file() and real != Path(path).resolve():
            kind = sniff(_head(str(real), HEAD_BYTES, False))
            if kind not in (None, "GTiff", "JP2OpenJPEG") or _head(str(real), 64, False).lstrip().startswith(b"<"):
                raise TerrainError(f"{name}: its label names {target[:80]!r}, which is a label or XML, not data",
                                   field=field)


def _check_sidecars(p: Path, name: str, field: str) -> None:
    """A sidecar GDAL would open as a raster (``.ovr``, ``.msk``, ``.aux``) must be a plain GeoTIFF."""
    for suffix in (".ovr", ".msk", ".aux", ".OVR", ".MSK", ".AUX"):
        for side in (p.with_name(p.name + suffix), p.with_suffix(suffix)):
            if side.is_file() and (not _inside(side, p.resolve().parent)
                                   or sniff(_head(str(side), HEAD_BYTES, False)) != "GTiff"):
                raise TerrainError(f"{name}: its sidecar {side.name} is not a GeoTIFF", field=field)


def check_size(ds, role: str, name: str, field: str = "path") -> None:
    """Refuse, from the header alone, a raster too large to be read: pixels, bands, one block's bytes.

    Examples
    --------
    >>> from rasterio.io import MemoryFile
    >>> with MemoryFile() as f, f.open(driver="GTiff", width=4, height=4, count=1, dtype="uint8") as ds:
    ...     check_size(ds, "ortho", "ortho.tif")
    """
    import numpy as np

    rows, cols = ds.height, ds.width
    limit = max_pixels(role)
    if ds.driver in FLAT_DRIVERS:
        limit = min(limit, FLAT_MAX_PIXELS)
    what = "cells" if role == "dem" else "pixels"
    if rows * cols > limit:
        raise TerrainError(f"{name}: {rows:,} x {cols:,} {what} is too large (over {limit:,} {what}"
                           f"{' for a ' + _NAMES[ds.driver] if ds.driver in FLAT_DRIVERS else ''}); "
                           "crop or resample it first", field=field)
    if ds.count > MAX_BANDS:
        raise TerrainError(f"{name}: {ds.count} bands is too many (at most {MAX_BANDS})", field=field)
    for (bh, bw), dtype in zip(ds.block_shapes, ds.dtypes):
        if bh * bw * np.dtype(dtype).itemsize > MAX_BLOCK_BYTES:
            raise TerrainError(f"{name}: its blocks of {bh:,} x {bw:,} {what} are too large to read "
                               f"(over {MAX_BLOCK_BYTES >> 20} MB each)", field=field)


def max_pixels(role: str, env=None) -> int:
    """The largest raster of a role, in cells or pixels: ``WITS_MAX_DEM_CELLS`` (default 2·10⁹),
    ``WITS_MAX_ORTHO_PIXELS`` (default 4·10⁹); each at least 10⁶.

    Examples
    --------
    >>> max_pixels("dem", {}), max_pixels("ortho", {"WITS_MAX_ORTHO_PIXELS": "3e9"})
    (2000000000, 3000000000)
    """
    env = os.environ if env is None else env
    var = LIMIT_VARS[role]
    text = env.get(var) or str(DEFAULT_LIMITS[role])
    try:
        value = float(text)
    except ValueError:
        value = 0.0
    if not (1e6 <= value <= 1e13 and value == int(value)):
        raise InputError(f"must be a whole number of pixels in [1e6, 1e13], got {text!r}", field=var)
    return int(value)


def _inside(p: Path, folder: Path) -> bool:
    return Path(p).resolve().is_relative_to(folder)


def _is_xml(head: bytes) -> bool:
    return head[:HEAD_BYTES].lstrip(b"\xef\xbb\xbf \t\r\n").startswith(b"<")


def _refusal(name: str, role: str, head: bytes, driver: str | None) -> str:
    what = "a DEM" if role == "dem" else "an orthoimage"
    allowed = [_NAMES[d] for d in DRIVERS[role]]
    must = f"{what} must be {', '.join(allowed[:-1])} or {allowed[-1]}"
    if driver is not None:
        return f"{name}: a {_NAMES[driver]} image is not {what} wits can read ({must})"
    if _is_xml(head):
        return (f"{name}: not a raster wits can read (its content is XML, such as a GDAL VRT, whose references "
                f"to other files are never followed; {must})")
    return f"{name}: not a raster wits can read (not a GeoTIFF, PDS3, PDS4, ISIS3, JPEG 2000, PNG or JPEG file)"


def _head(path: str, size: int, virtual: bool) -> bytes:
    """The first ``size`` bytes of a file (through GDAL's VSI for a virtual path)."""
    if not virtual:
        try:
            with open(path, "rb") as f:
                return f.read(size)
        except OSError:
            return b""
    from .vsi import read_head

    return read_head(path, size)
