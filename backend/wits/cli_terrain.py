"""``wits terrain add DEM [--ortho IMAGE] --name NAME [--copy]``: register terrain files.

Local mode (default) works on ``WITS_DATA_DIR`` / ``WITS_DATABASE_URL`` directly and prepares the
tile files in the foreground with a progress bar; ``--url URL --token TOKEN`` asks a running server
(``POST /api/terrains/register``, admin token) and follows its progress. ``DEM`` and ``IMAGE`` are
paths under ``WITS_TERRAIN_ROOTS`` (default ``{WITS_DATA_DIR}/import``) or ``s3://bucket/key``.
Exit codes: 0 registered and ready; 3 bad input (one line on stderr naming it).
"""
from __future__ import annotations

import os
import sys
import time

EXIT_OK, EXIT_BAD_INPUT = 0, 3


def add_parser(terrain_actions) -> None:
    """Register ``wits terrain add`` on the ``wits terrain`` subparsers."""
    add = terrain_actions.add_parser("add", help="register a DEM (and ortho) already on the server or in S3")
    add.add_argument("dem", help="DEM path (under WITS_TERRAIN_ROOTS) or s3://bucket/key")
    add.add_argument("--ortho", default=None, help="orthoimage path or s3://bucket/key")
    add.add_argument("--name", required=True, help="the terrain's name in wits")
    add.add_argument("--copy", action="store_true", help="copy the files into the data directory")
    add.add_argument("--url", default=None, help="register through this wits server instead of locally")
    add.add_argument("--token", default=os.environ.get("WITS_TOKEN"), help="admin API token (with --url)")
    add.set_defaults(handler=run)


def _absolute(text: str | None) -> str | None:
    """A local path as the roots compare it (relative to the working folder); s3:// URLs as given."""
    if text is None or text.startswith("s3://") or "://" in text:
        return text
    return os.path.abspath(text)


def run(args) -> int:
    from .errors import WitsError

    try:
        return _remote(args) if args.url else _local(args)
    except WitsError as exc:
        print(f"wits: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _bar(total_label: str):
    from tqdm import tqdm

    return tqdm(total=100, desc=total_label, unit="%", bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}",
                file=sys.stderr, disable=None)


def _local(args) -> int:
    from .terrains.preparation import prepare_record
    from .terrains.registration import register_terrain
    from .settings import Settings
    from .storage import plans as store
    from .storage.db import make_engine, migrate, session_factory, startup_lock
    from .terrain import published, tilestore
    from .terrain.sources import roots_from_env

    settings = Settings.from_env()
    settings.data_dir.mkdir(parents=True, exist_ok=True)
    published.configure(settings.data_dir, tilestore.parse(settings.tile_store), check=True)  # as the server does
    engine = make_engine(settings.database_url)
    with startup_lock(settings.database_url):
        migrate(settings.database_url)
    sessions = session_factory(engine)
    roots = roots_from_env(os.environ, settings.data_dir)
    with sessions.begin() as db:
        record = register_terrain(db, settings.data_dir, roots, name=args.name, dem=_absolute(args.dem),
                                  ortho=_absolute(args.ortho), copy=args.copy)
        terrain_id = record.id
    bar = _bar(f"preparing terrain {terrain_id}")
    status = "failed"
    try:
        status = prepare_record(sessions, settings.data_dir, terrain_id,
                                progress=lambda f: bar.update(int(f * 100) - bar.n))
    finally:
        bar.close()
        if status != "ready":  # failed or interrupted: leave no row behind
            with sessions.begin() as db:
                record = store.get_terrain(db, terrain_id)
                error = record.error
                store.delete_terrain(db, record)
    if status != "ready":
        print(f"wits: {error or 'preparation failed'}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"wits: terrain {terrain_id} {args.name!r} is ready")
    return EXIT_OK


def _remote(args) -> int:
    from .client.http import Transport

    transport = Transport(args.url, args.token, timeout=120)
    try:
        body = {"name": args.name, "dem": args.dem, "copy": bool(args.copy)}
        if args.ortho:
            body["ortho"] = args.ortho
        record = transport.json("POST", "/api/terrains/register", json=body)
        bar = _bar(f"preparing terrain {record['id']}")
        try:
            while record["status"] == "preparing":
                bar.update(int(record["progress"] * 100) - bar.n)
                time.sleep(1.0)
                record = transport.json("GET", f"/api/terrains/{record['id']}")
            bar.update(100 - bar.n if record["status"] == "ready" else 0)
        finally:
            bar.close()
    finally:
        transport.close()
    if record["status"] != "ready":
        print(f"wits: {record['error'] or 'preparation failed'}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"wits: terrain {record['id']} {args.name!r} is ready")
    return EXIT_OK
