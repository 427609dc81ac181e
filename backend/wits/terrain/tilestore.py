"""Prepared tile files in S3-compatible object storage (``WITS_TILE_STORE``, docs/tiles.md "Tile store").

A version's files are published to ``{store}/{version}/`` (``dem.tif``, ``hillshade.tif``,
``ortho.tif``, ``pyramid/level_k.npy``) with ``meta.json`` uploaded last: a version whose
``meta.json`` exists is complete, and one without it is never used. Each object is one PUT (or
one multipart upload, completed atomically), so two replicas publishing the same version at once
replace objects with identical content and never expose a half-written one. Uploaded and copied
terrain files go to ``{store}/terrains/{name}``. Credentials and the endpoint are the standard
AWS variables, as for ``/vsis3/`` reads (:func:`wits.terrain.sources.gdal_env`).
"""
from __future__ import annotations

import json
import os
import re
import threading
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError, TerrainError
from .sources import _split_s3

VAR = "WITS_TILE_STORE"
_LEVEL = re.compile(r"^pyramid/level_[0-9]{1,3}\.npy$")
_CHUNK = 64 << 20  # multipart above 64 MB, in 64 MB parts (S3 allows 10,000 parts: 640 GB a file)


def parse(text: str | None) -> "TileStore | None":
    """The store named by ``WITS_TILE_STORE``, or None when unset or empty (local tiles only).

    Raises :class:`wits.InputError` (field ``WITS_TILE_STORE``) unless it is ``s3://bucket[/prefix]``.

    Examples
    --------
    >>> parse("s3://wits-tiles/prod").url
    's3://wits-tiles/prod/'
    >>> parse("") is None
    True
    >>> parse("/srv/tiles")
    Traceback (most recent call last):
    ...
    wits.errors.InputError: WITS_TILE_STORE: '/srv/tiles' is not s3://bucket[/prefix]
    """
    if text is None or not text.strip():
        return None
    text = text.strip()
    if not text.startswith("s3://"):
        raise InputError(f"{text[:200]!r} is not s3://bucket[/prefix]", field=VAR)
    bucket, key = _split_s3(text, VAR)
    prefix = key.strip("/")
    if "//" in prefix:
        raise InputError(f"{text[:200]!r} has an empty path segment", field=VAR)
    return TileStore(bucket, prefix + "/" if prefix else "")


def _why(exc) -> str:
    """A store failure in words without credentials or server details."""
    from botocore.exceptions import ClientError, EndpointConnectionError, NoCredentialsError

    if isinstance(exc, ClientError):
        code = str(exc.response.get("Error", {}).get("Code", ""))
        status = exc.response.get("ResponseMetadata", {}).get("HTTPStatusCode")
        if code == "NoSuchBucket" or (status == 404 and code in ("404", "NotFound")):
            return "no such bucket"
        if status in (401, 403) or "AccessDenied" in code or "Signature" in code or "InvalidAccessKey" in code:
            return "access denied by the object store (check the AWS_* credentials)"
        return f"the object store refused the request ({code or status})"
    if isinstance(exc, NoCredentialsError):
        return "no credentials (set AWS_ACCESS_KEY_ID and AWS_SECRET_ACCESS_KEY)"
    if isinstance(exc, EndpointConnectionError):
        return "the object store cannot be reached"
    return f"the object store cannot be reached or refused the request ({type(exc).__name__})"


@dataclass(frozen=True)
class TileStore:
    """One bucket and key prefix (``""`` or ending with ``/``) holding prepared versions and terrain files."""

    bucket: str
    prefix: str = ""
    _state: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def url(self) -> str:
        return f"s3://{self.bucket}/{self.prefix}"

    def key(self, *parts: str) -> str:
        """The object key of ``parts`` under the prefix: ``key(version, "dem.tif")``."""
        return self.prefix + "/".join(parts)

    def gdal_path(self, *parts: str) -> str:
        """What GDAL opens: ``/vsis3/{bucket}/{prefix}{parts}``.

        Examples
        --------
        >>> TileStore("tiles", "a/").gdal_path("0123456789abcdef", "dem.tif")
        '/vsis3/tiles/a/0123456789abcdef/dem.tif'
        """
        return f"/vsis3/{self.bucket}/{self.key(*parts)}"

    def client(self, env=None):
        """A boto3 S3 client from the AWS variables (one per store and process; boto3 clients are thread-safe)."""
        with self._state.setdefault("lock", threading.Lock()):
            if "client" not in self._state or env is not None:
                import boto3
                from botocore.config import Config

                env = os.environ if env is None else env
                endpoint = env.get("AWS_ENDPOINT_URL_S3") or env.get("AWS_ENDPOINT_URL") or None
                config = Config(connect_timeout=10, read_timeout=60, retries={"max_attempts": 3, "mode": "standard"},
                                # Path-style for MinIO, moto, Ceph; checksums only where S3 needs them,
                                # since several S3-compatible servers reject the newer default ones.
                                s3={"addressing_style": "path"} if endpoint else None,
                                request_checksum_calculation="when_required",
                                response_checksum_validation="when_required")
                session = boto3.session.Session(
                    aws_access_key_id=env.get("AWS_ACCESS_KEY_ID") or None,
                    aws_secret_access_key=env.get("AWS_SECRET_ACCESS_KEY") or None,
                    aws_session_token=env.get("AWS_SESSION_TOKEN") or None,
                    region_name=env.get("AWS_REGION") or env.get("AWS_DEFAULT_REGION") or "us-east-1")
                self._state["client"] = session.client("s3", endpoint_url=endpoint, config=config)
            return self._state["client"]

    def check(self, env=None) -> None:
        """Refuse a store that cannot be used: :class:`wits.InputError` naming ``WITS_TILE_STORE``.

        Called at server start, so a wrong bucket or key stops the replica instead of failing every
        preparation later.
        """
        try:
            self.client(env).head_bucket(Bucket=self.bucket)
        except Exception as exc:  # noqa: BLE001 - boto3 raises several families; all mean "unusable"
            raise InputError(f"{self.url}: {_why(exc)}", field=VAR) from None

    def _fail(self, what: str, exc) -> TerrainError:
        return TerrainError(f"the tile store {self.url} cannot {what}: {_why(exc)}", field="tile_store")

    def exists(self, *parts: str) -> bool:
        """Whether the object ``key(*parts)`` exists."""
        from botocore.exceptions import ClientError

        try:
            self.client().head_object(Bucket=self.bucket, Key=self.key(*parts))
            return True
        except ClientError as exc:
            if exc.response.get("ResponseMetadata", {}).get("HTTPStatusCode") == 404:
                return False
            raise self._fail(f"be asked for {'/'.join(parts)}", exc) from None
        except Exception as exc:  # noqa: BLE001
            raise self._fail(f"be asked for {'/'.join(parts)}", exc) from None

    def has(self, version: str) -> bool:
        """Whether ``version`` is published whole (its ``meta.json`` exists; other files alone do not count)."""
        return self.exists(version, "meta.json")

    def put_file(self, path, *parts: str) -> None:
        """Upload a local file to ``key(*parts)`` (multipart above 64 MB)."""
        from boto3.s3.transfer import TransferConfig

        config = TransferConfig(multipart_threshold=_CHUNK, multipart_chunksize=_CHUNK, max_concurrency=4)
        try:
            self.client().upload_file(str(path), self.bucket, self.key(*parts), Config=config)
        except Exception as exc:  # noqa: BLE001
            raise self._fail(f"store {'/'.join(parts)}", exc) from None

    def publish(self, folder, version: str) -> None:
        """Upload a prepared folder as ``{store}/{version}/``, ``meta.json`` last.

        A referenced ortho on this server's disk is uploaded as ``ortho.tif`` (other replicas cannot
        read this disk); one referenced in S3 stays referenced.

        Examples
        --------
        >>> store.publish(scratch / "0123456789abcdef", "0123456789abcdef")  # doctest: +SKIP
        """
        folder = Path(folder)
        meta = json.loads((folder / "meta.json").read_text())
        ortho = meta.get("ortho")
        if meta.get("ortho_referenced") and ortho and not str(ortho).startswith("/vsi"):
            self.put_file(ortho, version, "ortho.tif")
            meta.update(ortho="ortho.tif", ortho_referenced=False)
        for path in sorted(p for p in folder.rglob("*") if p.is_file() and p.name != "meta.json"):
            self.put_file(path, version, *path.relative_to(folder).parts)
        try:
            self.client().put_object(Bucket=self.bucket, Key=self.key(version, "meta.json"),
                                     Body=json.dumps(meta, indent=1).encode(), ContentType="application/json")
        except Exception as exc:  # noqa: BLE001
            raise self._fail("store meta.json", exc) from None

    def fetch(self, version: str, dest, *, levels: bool = True) -> dict | None:
        """Download a published version's ``meta.json`` (and pyramid levels) into ``dest``; None if unpublished.

        The ``meta.json`` written to ``dest`` references the COGs in the store (``/vsis3/...``), so
        :func:`wits.terrain.prepare.read_meta` of ``dest`` gives what the tile readers open, and the
        pyramid levels (``levels=False``: later, by :meth:`fetch_levels`) are local files to memory-map.
        """
        from botocore.exceptions import ClientError

        dest = Path(dest)
        try:
            body = self.client().get_object(Bucket=self.bucket, Key=self.key(version, "meta.json"))["Body"].read()
        except ClientError as exc:
            if exc.response.get("ResponseMetadata", {}).get("HTTPStatusCode") == 404:
                return None
            raise self._fail(f"give version {version}", exc) from None
        except Exception as exc:  # noqa: BLE001
            raise self._fail(f"give version {version}", exc) from None
        meta = json.loads(body)
        if levels:
            self.fetch_levels(version, dest, meta)
        for key in ("dem", "hillshade", "ortho"):
            if meta.get(key) and not meta.get(f"{key}_referenced"):
                meta[key], meta[f"{key}_referenced"] = self.gdal_path(version, meta[key]), True
        meta["store"] = self.url
        (dest / "meta.json").write_text(json.dumps(meta, indent=1))
        return meta

    def fetch_levels(self, version: str, dest, meta: dict) -> None:
        """Download the pyramid levels ``meta`` names into ``dest`` (each via a ``.part`` name; present ones kept)."""
        dest = Path(dest)
        for level in meta.get("pyramid", []):
            if not _LEVEL.match(str(level)):  # a store's meta.json names only its own level files
                raise TerrainError(f"{self.url}{version}/meta.json names {str(level)[:80]!r}", field="tile_store")
            target = dest / level
            if target.exists():  # moved from the folder just published
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            try:
                self.client().download_file(self.bucket, self.key(version, level), str(target) + ".part")
            except Exception as exc:  # noqa: BLE001
                raise self._fail(f"give {version}/{level}", exc) from None
            os.replace(str(target) + ".part", target)
