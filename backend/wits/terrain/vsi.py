"""GDAL's virtual file system calls that rasterio does not expose: stat and HTTP headers.

rasterio opens ``/vsis3/`` datasets but has no binding for ``VSIStatExL`` or
``VSIGetFileMetadata``; both live in the very libgdal rasterio loaded, so they are called
through :mod:`ctypes` on that library. They run under the caller's ``rasterio.Env`` (the
same GDAL configuration: endpoint, credentials, caches). When the library cannot be found
(a rasterio built against a system GDAL under another name) :func:`stat` answers ``None``
and callers fall back to opening the dataset.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import glob
import os
from functools import lru_cache

_STAT_EXISTS, _STAT_SIZE, _STAT_SET_ERROR = 0x1, 0x4, 0x8  # cpl_vsi.h VSI_STAT_*_FLAG
_STAT_BUF = 1024  # >= sizeof(struct stat64) on every platform GDAL supports


@lru_cache(maxsize=1)
def _gdal():
    import rasterio

    here = os.path.dirname(rasterio.__file__)
    found = sorted(glob.glob(here + ".libs/libgdal*.so*")) + sorted(glob.glob(here + "/.dylibs/libgdal*"))
    name = found[0] if found else ctypes.util.find_library("gdal")
    if not name:
        return None
    try:
        lib = ctypes.CDLL(name)  # the already loaded library: dlopen returns the same handle
    except OSError:
        return None
    lib.VSIStatExL.argtypes = [ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int]
    lib.VSIStatExL.restype = ctypes.c_int
    lib.VSIGetFileMetadata.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_void_p]
    lib.VSIGetFileMetadata.restype = ctypes.POINTER(ctypes.c_char_p)
    lib.CSLDestroy.argtypes = [ctypes.POINTER(ctypes.c_char_p)]
    lib.VSICurlPartialClearCache.argtypes = [ctypes.c_char_p]
    lib.VSIFOpenL.argtypes, lib.VSIFOpenL.restype = [ctypes.c_char_p, ctypes.c_char_p], ctypes.c_void_p
    lib.VSIFReadL.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t, ctypes.c_void_p]
    lib.VSIFReadL.restype = ctypes.c_size_t
    lib.VSIFCloseL.argtypes = [ctypes.c_void_p]
    return lib


def read_head(gdal_path: str, size: int) -> bytes:
    """The first ``size`` bytes of a GDAL virtual file (empty if it cannot be read), one ranged read.

    Examples
    --------
    >>> from rasterio.io import MemoryFile
    >>> with MemoryFile(b"II*\\0rest", filename="x.tif") as f:
    ...     read_head(f.name, 4)
    b'II*\\x00'
    """
    lib = _gdal()
    if lib is None:
        return b""
    fp = lib.VSIFOpenL(os.fsencode(gdal_path), b"rb")
    if not fp:
        return b""
    try:
        buf = ctypes.create_string_buffer(size)
        n = lib.VSIFReadL(buf, 1, size, fp)
        return buf.raw[:n]
    finally:
        lib.VSIFCloseL(fp)


def stat(gdal_path: str) -> dict | None:
    """Existence, size, modification time and ETag of a GDAL virtual file (``/vsis3/...``).

    Parameters
    ----------
    gdal_path : str
        A path GDAL understands; call it inside ``rasterio.Env(**gdal_env())`` for S3.

    Returns
    -------
    dict or None
        ``{"exists": bool, "size": int | None, "mtime": str | None, "etag": str | None}``;
        ``None`` if GDAL's functions are not reachable from Python here.

    Examples
    --------
    >>> stat("/vsimem/nothing-here.tif")["exists"]
    False
    """
    lib = _gdal()
    if lib is None:
        return None
    buf = ctypes.create_string_buffer(_STAT_BUF)
    path = os.fsencode(gdal_path)
    if lib.VSIStatExL(path, buf, _STAT_EXISTS | _STAT_SIZE | _STAT_SET_ERROR) != 0:
        return {"exists": False, "size": None, "mtime": None, "etag": None}
    headers = {}
    md = lib.VSIGetFileMetadata(path, b"HEADERS", None)
    if md:
        i = 0
        while md[i]:
            key, _, value = md[i].decode("utf-8", "replace").partition("=")
            headers[key.lower()] = value
            i += 1
        lib.CSLDestroy(md)
    size = headers.get("content-length")
    if "content-range" in headers:  # GDAL probes with a ranged GET: the total follows the '/'
        size = headers["content-range"].rpartition("/")[2]
    return {"exists": True, "size": int(size) if size and size.isdigit() else None,
            "mtime": headers.get("last-modified"), "etag": headers.get("etag", "").strip('"') or None}


def forget(gdal_path: str) -> None:
    """Drop GDAL's cached knowledge of a network file (after it was replaced or refused).

    Examples
    --------
    >>> forget("/vsis3/bucket/dem.tif")
    """
    lib = _gdal()
    if lib is not None:
        lib.VSICurlPartialClearCache(os.fsencode(gdal_path))


def failure(gdal_path: str) -> str:
    """Why a network object cannot be opened, in words that hold no credential or server detail.

    Examples
    --------
    >>> failure("/vsimem/nothing-here.tif")
    'the object store cannot be reached or refused the request'
    """
    import rasterio
    from rasterio import _err as cple

    denied = (cple.CPLE_AWSAccessDeniedError, cple.CPLE_AWSInvalidCredentialsError,
              cple.CPLE_AWSSignatureDoesNotMatchError, cple.CPLE_AWSError)

    try:
        with rasterio.open(gdal_path):
            return "cannot be read"
    except Exception as exc:  # GDAL raises its CPLE_* classes chained under RasterioIOError
        chain, e = [], exc
        while e is not None and len(chain) < 5:
            chain.append(e)
            e = e.__cause__ or e.__context__
        text = " ".join(str(e) for e in chain)
        kinds = {type(e) for e in chain}
        if cple.CPLE_AWSBucketNotFoundError in kinds:
            return "no such bucket"
        if cple.CPLE_AWSObjectNotFoundError in kinds or "404" in text:
            return "no such object"
        if kinds & set(denied) or "403" in text or "401" in text:
            return "access denied by the object store (check the AWS_* credentials)"
        return "the object store cannot be reached or refused the request"
