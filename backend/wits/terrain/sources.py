"""Where terrain files may be read from: data roots, source paths and S3 object storage.

Registration never opens a path a client names unless it lies inside one of the roots of
``WITS_TERRAIN_ROOTS`` (docs/tiles.md "Sources and roots"): local folders (symlinks
followed) and ``s3://bucket[/prefix]`` entries read through GDAL's ``/vsis3/``. Errors name
the input as given, never the server folder it resolved to, and never a credential.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from urllib.parse import urlsplit

from rasterio.session import Session

from ..errors import InputError, TerrainError

ROOTS_VAR = "WITS_TERRAIN_ROOTS"
_SECRET_VARS = ("AWS_SECRET_ACCESS_KEY", "AWS_SESSION_TOKEN", "AWS_ACCESS_KEY_ID")


@dataclass(frozen=True)
class Root:
    """One allowed place: a local folder (``kind="file"``) or an S3 bucket and key prefix."""

    kind: str                 # "file" | "s3"
    path: Path | None = None  # resolved folder (file roots)
    bucket: str = ""          # s3 roots
    prefix: str = ""          # "" (whole bucket) or "some/prefix/" (always ends with "/")

    def __str__(self) -> str:
        return str(self.path) if self.kind == "file" else f"s3://{self.bucket}/{self.prefix}"


@dataclass(frozen=True)
class Source:
    """A terrain input that passed :func:`resolve`.

    ``uri`` is the text as given, ``gdal_path`` what rasterio opens (a real local path or
    ``/vsis3/bucket/key``), ``name`` the file name shown to users (no server folder),
    ``size``/``mtime``/``etag`` what identifies its content (``None`` where unknown).
    """

    uri: str
    gdal_path: str
    kind: str  # "file" | "s3"
    name: str
    size: int | None = None
    mtime: str | None = None
    etag: str | None = None

    @property
    def fingerprint(self) -> str:
        """``uri|size|mtime|etag``: changes whenever the file is replaced (for versions, caches)."""
        return f"{self.uri}|{self.size}|{self.mtime}|{self.etag}"


def roots_from_env(env=None, data_dir=None) -> list[Root]:
    """The roots of ``WITS_TERRAIN_ROOTS`` (default: ``{data_dir}/import``).

    Entries are separated by ``:``. Since ``s3://`` itself holds a colon, an entry that is
    exactly ``s3`` followed by one starting with ``//`` is read as one S3 URL, so
    ``/srv/dems:s3://mars/hirise:/mnt/ortho`` is three roots. Folders must be absolute;
    a folder whose own name contains ``:`` cannot be a root.

    Examples
    --------
    >>> [str(r) for r in roots_from_env({"WITS_TERRAIN_ROOTS": "/srv/dems:s3://mars/hirise"})]
    ['/srv/dems', 's3://mars/hirise/']
    >>> [str(r) for r in roots_from_env({}, data_dir="/var/wits")]
    ['/var/wits/import']
    """
    env = os.environ if env is None else env
    text = env.get(ROOTS_VAR, "")
    if not text.strip():
        base = Path(data_dir if data_dir is not None else env.get("WITS_DATA_DIR", "data"))
        return [Root("file", path=(base / "import").resolve())]
    if "\0" in text:
        raise InputError("must not contain a NUL character", field=ROOTS_VAR)
    parts, entries = text.split(":"), []
    i = 0
    while i < len(parts):
        if parts[i] == "s3" and i + 1 < len(parts) and parts[i + 1].startswith("//"):
            entries.append("s3:" + parts[i + 1])
            i += 2
        else:
            entries.append(parts[i])
            i += 1
    roots = []
    for entry in (e.strip() for e in entries):
        if not entry:
            continue  # "a::b" or a trailing ':'
        if entry.startswith("s3://"):
            bucket, key = _split_s3(entry, ROOTS_VAR)
            prefix = key.strip("/")
            roots.append(Root("s3", bucket=bucket, prefix=prefix + "/" if prefix else ""))
        elif "://" in entry or not entry.startswith("/"):
            raise InputError(f"{entry!r} is neither an absolute folder nor s3://bucket[/prefix]",
                             field=ROOTS_VAR)
        else:
            roots.append(Root("file", path=Path(entry).resolve()))
    if not roots:
        raise InputError("names no folder and no s3:// root", field=ROOTS_VAR)
    return roots


def resolve(text, roots: list[Root], field: str = "dem", *, env=None) -> Source:
    """Check a terrain input against the roots and that it exists; never opens it as a raster.

    Parameters
    ----------
    text : str
        An absolute server path or ``s3://bucket/key``, as a client sent it.
    roots : list of Root
        From :func:`roots_from_env`.
    field : str
        The input's name in errors (``"dem"``, ``"ortho"``).
    env : mapping, optional
        Environment for S3 access (:func:`gdal_env`); default ``os.environ``.

    Raises
    ------
    InputError
        Empty, NUL, relative, ``..``, or outside every root.
    TerrainError
        Inside a root but missing, a folder, or an object that cannot be read.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp()); (d / "dem.tif").write_bytes(b"x")
    1
    >>> resolve(str(d / "dem.tif"), [Root("file", path=d.resolve())]).name
    'dem.tif'
    """
    if not isinstance(text, str) or not text.strip():
        raise InputError("must name a file (an absolute path or s3://bucket/key)", field=field)
    if "\0" in text:
        raise InputError("must not contain a NUL character", field=field)
    if text.startswith("s3://"):
        return _resolve_s3(text, roots, field, env)
    if "://" in text or text.startswith("/vsi"):  # no /vsicurl/, /vsizip/...: GDAL would follow them
        raise InputError(f"{text!r}: only server paths and s3:// URLs are read", field=field)
    p = PurePosixPath(text)
    if not p.is_absolute():
        raise InputError(f"{text!r} is a relative path; give an absolute one", field=field)
    if ".." in p.parts:
        raise InputError(f"{text!r} must not contain '..'", field=field)
    real = Path(text).resolve()  # follows every symlink, so a link cannot lead out of a root
    if not any(r.kind == "file" and real.is_relative_to(r.path) for r in roots):
        raise InputError(f"{text!r} is outside the terrain roots ({ROOTS_VAR})", field=field)
    if real.is_dir():
        raise TerrainError(f"{text!r} is a folder, not a terrain file", field=field)
    try:
        st = real.stat()
    except OSError:
        raise TerrainError(f"{text!r}: no such file", field=field) from None
    return Source(uri=text, gdal_path=str(real), kind="file", name=real.name, size=st.st_size,
                  mtime=str(st.st_mtime_ns))


def _split_s3(text: str, field: str) -> tuple[str, str]:
    u = urlsplit(text)
    bucket = u.netloc
    # S3 bucket names: 3-63 of [a-z0-9.-]; anything else (a user:password@, a port) is refused.
    if not (3 <= len(bucket) <= 63 and all(c.islower() or c.isdigit() or c in ".-" for c in bucket)):
        raise InputError(f"{text!r}: {bucket!r} is not an S3 bucket name", field=field)
    if u.query or u.fragment:
        raise InputError(f"{text!r}: an s3:// URL has no query or fragment", field=field)
    key = u.path.lstrip("/")
    if any(part in (".", "..") for part in key.split("/")):
        raise InputError(f"{text!r} must not contain '.' or '..' segments", field=field)
    return bucket, key


def _resolve_s3(text: str, roots: list[Root], field: str, env) -> Source:
    from . import vsi

    bucket, key = _split_s3(text, field)
    if not key or key.endswith("/"):
        raise InputError(f"{text!r} names a bucket or prefix, not an object", field=field)
    if not any(r.kind == "s3" and r.bucket == bucket and key.startswith(r.prefix) for r in roots):
        raise InputError(f"{text!r} is outside the terrain roots ({ROOTS_VAR})", field=field)
    gdal_path = f"/vsis3/{bucket}/{key}"
    name = key.rsplit("/", 1)[-1]
    import rasterio

    with rasterio.Env(**gdal_env(env)):
        vsi.forget(gdal_path)  # ask the store itself, not what this process saw before
        st = vsi.stat(gdal_path)
        if st is None or not st["exists"]:
            why = vsi.failure(gdal_path)
            vsi.forget(gdal_path)  # GDAL caches a failure by URL: the object may come, keys change
            raise TerrainError(f"{text!r}: {why}", field=field)
    return Source(uri=text, gdal_path=gdal_path, kind="s3", name=name, size=st["size"],
                  mtime=st["mtime"], etag=st["etag"])


def gdal_env(env=None) -> dict:
    """GDAL options for reading ``/vsis3/`` from the standard AWS variables.

    ``AWS_ACCESS_KEY_ID``, ``AWS_SECRET_ACCESS_KEY``, ``AWS_SESSION_TOKEN`` (handed to
    rasterio as a session: ``rasterio.Env`` refuses them as plain options), ``AWS_REGION``
    (or ``AWS_DEFAULT_REGION``), ``AWS_ENDPOINT_URL_S3`` or ``AWS_ENDPOINT_URL`` for an
    S3-compatible server (MinIO: path-style addressing, plain HTTP if the URL says so),
    ``AWS_NO_SIGN_REQUEST``; plus directory listing off and a read cache.

    Examples
    --------
    >>> opts = gdal_env({"AWS_ENDPOINT_URL": "http://127.0.0.1:9000", "AWS_REGION": "us-east-1"})
    >>> opts["AWS_S3_ENDPOINT"], opts["AWS_HTTPS"], opts["AWS_VIRTUAL_HOSTING"]
    ('127.0.0.1:9000', 'NO', 'FALSE')
    >>> import rasterio
    >>> with rasterio.Env(**opts):
    ...     pass
    """
    env = os.environ if env is None else env
    opts = {
        "GDAL_DISABLE_READDIR_ON_OPEN": "EMPTY_DIR",  # no LIST of the bucket on every open
        # GDAL's process-wide cache of network byte ranges (default 16 MB): COG headers and
        # tiles read once per process. (VSI_CACHE would add a cache per open file, local ones too.)
        "CPL_VSIL_CURL_CACHE_SIZE": str(128 << 20),
        "GDAL_HTTP_MAX_RETRY": "2", "GDAL_HTTP_RETRY_DELAY": "0.5",
        "GDAL_HTTP_CONNECTTIMEOUT": "10", "GDAL_HTTP_TIMEOUT": "60",
    }
    region = env.get("AWS_REGION") or env.get("AWS_DEFAULT_REGION")
    if region:
        opts["AWS_REGION"] = region
    endpoint = env.get("AWS_ENDPOINT_URL_S3") or env.get("AWS_ENDPOINT_URL")
    if endpoint:
        u = urlsplit(endpoint)
        if u.scheme not in ("http", "https") or not u.hostname or u.path.strip("/"):
            raise InputError(f"{endpoint!r} must be http(s)://host[:port]", field="AWS_ENDPOINT_URL")
        opts["AWS_S3_ENDPOINT"] = u.netloc.rpartition("@")[2]
        opts["AWS_HTTPS"] = "YES" if u.scheme == "https" else "NO"
        opts["AWS_VIRTUAL_HOSTING"] = "FALSE"  # bucket in the path: MinIO, moto, Ceph
    if str(env.get("AWS_NO_SIGN_REQUEST", "")).upper() in ("YES", "TRUE", "1"):
        opts["AWS_NO_SIGN_REQUEST"] = "YES"
    creds = {k: env[k] for k in _SECRET_VARS if env.get(k)}
    if "AWS_ACCESS_KEY_ID" in creds and "AWS_SECRET_ACCESS_KEY" in creds:
        opts["session"] = StaticCredentials(creds)
    return opts


def configure_gdal(env=None) -> None:
    """Apply :func:`gdal_env` to GDAL's process-wide configuration (every thread, every read).

    Called once at process start (``wits`` CLI), so code that opens ``/vsis3/`` paths without its
    own ``rasterio.Env`` (registration, preparation, tile reads) reaches the configured store and
    never a default AWS endpoint; and bounds GDAL's block cache (:func:`gdal_cache_mb`).

    Examples
    --------
    >>> configure_gdal({})  # no AWS_* variables: only GDAL's block cache is set (256 MB)
    """
    from rasterio.env import set_gdal_config

    from .untrusted import max_pixels

    max_pixels("dem", env), max_pixels("ortho", env)  # a bad WITS_MAX_DEM_CELLS / _ORTHO_PIXELS stops the start
    # GDAL's block cache is process-wide and defaults to 5 % of the machine's memory (1.2 GB on
    # 24 GB): tile reads of a server would fill it. An integer is bytes to rasterio.
    set_gdal_config("GDAL_CACHEMAX", gdal_cache_mb(env) << 20)
    opts = gdal_env(env)
    session = opts.pop("session", None)
    if session is None and "AWS_S3_ENDPOINT" not in opts and "AWS_NO_SIGN_REQUEST" not in opts:
        return
    for key, value in {**opts, **(session.get_credential_options() if session else {})}.items():
        set_gdal_config(key, value)


def gdal_cache_mb(env=None) -> int:
    """GDAL's block cache for a wits process in MB: ``WITS_GDAL_CACHE_MB``, default 256.

    Examples
    --------
    >>> gdal_cache_mb({}), gdal_cache_mb({"WITS_GDAL_CACHE_MB": "64"})
    (256, 64)
    """
    env = os.environ if env is None else env
    text = env.get("WITS_GDAL_CACHE_MB") or "256"
    try:
        mb = int(text)
    except ValueError:
        mb = 0
    if not 16 <= mb <= 65536:
        raise InputError(f"must be a whole number of MB in [16, 65536], got {text!r}", field="WITS_GDAL_CACHE_MB")
    return mb


class StaticCredentials(Session):
    """A rasterio session holding given AWS keys (rasterio's own AWSSession needs boto3)."""

    def __init__(self, credentials: dict):
        self._credentials = dict(credentials)

    @classmethod
    def hascreds(cls, config) -> bool:
        return "AWS_ACCESS_KEY_ID" in config and "AWS_SECRET_ACCESS_KEY" in config

    @property
    def credentials(self) -> dict:
        return {k.lower(): v for k, v in self._credentials.items()}

    def get_credential_options(self) -> dict:
        return dict(self._credentials)

    def __repr__(self) -> str:  # never print a secret in a log or a traceback
        return "StaticCredentials(AWS_ACCESS_KEY_ID=***)"
