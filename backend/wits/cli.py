"""The ``wits`` command line: ``wits terrain info FILE``, ``wits terrain convert FILE OUT.tif``,
``wits terrain add DEM --name NAME`` (in :mod:`wits.cli_terrain`), ``wits serve``,
``wits simulate ...`` (in :mod:`wits.cli_simulate`).

Exit codes scripts can rely on: 0 done, 3 bad input (the message names it); ``wits simulate`` also
answers 1 for a risky drive and 2 for a collision or a limit violation.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .errors import WitsError

EXIT_OK, EXIT_BAD_INPUT = 0, 3


class _Parser(argparse.ArgumentParser):
    """A usage error is bad input: exit 3, not argparse's 2 (``wits simulate`` answers 2 for a collision)."""

    def error(self, message: str):
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    from .cli_drive import add_parser as add_drive
    from .cli_plan import add_parser as add_plan
    from .cli_simulate import add_parser as add_simulate
    from .cli_terrain import add_parser as add_terrain

    parser = _Parser(prog="wits", description="Plan rover drives on real terrain.")
    sub = parser.add_subparsers(dest="command", required=True)
    terrain = sub.add_parser("terrain", help="inspect and convert DEM files").add_subparsers(dest="action",
                                                                                         required=True)
    info = terrain.add_parser("info", help="metadata, valid fraction and height range of a DEM")
    info.add_argument("file")
    info.add_argument("--band", type=int, default=None, help="height band of a multi-band file (1-based)")
    info.add_argument("--json", action="store_true", help="print JSON instead of text")
    convert = terrain.add_parser("convert", help="write a DEM as a tiled, compressed Cloud-Optimised GeoTIFF")
    convert.add_argument("file")
    convert.add_argument("out", help="output .tif")
    convert.add_argument("--band", type=int, default=None)
    add_terrain(terrain)
    serve = sub.add_parser("serve", help="run the web service (settings from WITS_* variables)")
    serve.add_argument("--host", default=None, help="default WITS_HOST or 127.0.0.1")
    serve.add_argument("--port", type=int, default=None, help="default WITS_PORT or 8000")
    sub.add_parser("worker", help="run background jobs only, no web service (settings from WITS_* variables)")
    add_simulate(sub)
    add_plan(sub)
    add_drive(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        from .terrain.sources import configure_gdal

        configure_gdal()  # AWS_* variables -> GDAL's /vsis3/ settings, for every read of the process
        if hasattr(args, "handler"):  # commands in modules of their own (cli_plan, cli_simulate)
            return args.handler(args)
        if args.command == "terrain" and args.action == "info":
            return _info(args)
        if args.command == "terrain" and args.action == "convert":
            return _convert(args)
        if args.command == "serve":
            return _serve(args)
        if args.command == "worker":
            return _worker()
    except WitsError as exc:
        print(f"wits: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return EXIT_OK


def _info(args) -> int:
    from .terrain import Terrain

    info = Terrain.open(args.file, band=args.band).info()
    if args.json:
        print(json.dumps(info, indent=2))
        return EXIT_OK
    rows, cols = info["shape"]
    x0, y0, x1, y1 = info["bounds"]
    z0, z1 = info["z_range"]
    crs = (info["crs"] or "none (local metres)").split(",")[0].removeprefix('PROJCS["').rstrip('"')
    print(f"file           {info['source']} ({info['driver']})")
    print(f"body           {info['body'] or 'unknown'}")
    print(f"crs            {crs}{' (reprojected from geographic)' if info['reprojected'] else ''}")
    print(f"size           {cols} x {rows} cells of {info['cell_size'][0]:g} x {info['cell_size'][1]:g} m")
    print(f"bounds         x {x0:.3f} .. {x1:.3f}, y {y0:.3f} .. {y1:.3f} m")
    print(f"heights        {z0:.3f} .. {z1:.3f} m")
    print(f"valid          {info['valid_fraction'] * 100:.2f} % of cells")
    return EXIT_OK


def _convert(args) -> int:
    from .terrain import Terrain
    from .terrain.export import write_cog

    terrain = Terrain.open(args.file, band=args.band)
    out = write_cog(terrain, Path(args.out))
    print(f"wrote {out} ({terrain.shape[1]} x {terrain.shape[0]} cells, Cloud-Optimised GeoTIFF)")
    return EXIT_OK


def _serve(args) -> int:
    import dataclasses

    import uvicorn

    from .api import create_app
    from .api.protocol import head_deadline
    from .settings import Settings

    settings = Settings.from_env()
    settings = dataclasses.replace(settings, host=args.host or settings.host, port=args.port or settings.port)
    app = create_app(settings)
    print(f"wits: serving at http://{settings.host}:{settings.port}/ (API docs at /api/docs)", flush=True)
    # Idle keep-alive connections stay open 75 s, longer than clients (httpx 5 s) and the compose proxy
    # (60 s) keep theirs: the client always closes first, so no request goes out on a connection that the
    # server is closing at that moment (uvicorn's 5 s default raced httpx's 5 s under load).
    # The request line and headers within WITS_HEADER_TIMEOUT_S (api/protocol.py); X-Forwarded-* only from
    # WITS_TRUSTED_PROXIES (api/forwarded.py), so uvicorn's own proxy headers (FORWARDED_ALLOW_IPS) are off.
    uvicorn.run(app, host=settings.host, port=settings.port, log_level="warning", timeout_graceful_shutdown=5,
                timeout_keep_alive=75, http=head_deadline(settings.header_timeout_s), proxy_headers=False)
    return EXIT_OK


def _worker() -> int:
    """Take jobs from the database until SIGTERM or SIGINT (docs/deployment.md: scaled like the web replicas)."""
    import os
    import signal
    import threading

    from .jobs.kinds import KINDS
    from .jobs.runner import JobRunner
    from .settings import Settings
    from .storage import make_engine, migrate, session_factory, startup_lock

    settings = Settings.from_env()
    with startup_lock(settings.database_url):
        migrate(settings.database_url)
    engine = make_engine(settings.database_url)
    publisher = None
    if settings.database_url.startswith("postgresql"):  # plan jobs' progress, to the servers' plan sockets
        from .api.presence import Presence
        from .storage.notify import Publisher

        publisher = Publisher(settings.database_url).start()
    on_change = Presence(publish=publisher.publish).job_changed if publisher else None
    runner = JobRunner(session_factory(engine), settings.data_dir, KINDS, database_url=settings.database_url,
                       on_change=on_change)
    stop = threading.Event()
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: stop.set())
    runner.start(always=True)
    print(f"wits: worker {runner.name} taking jobs", flush=True)
    # The compose healthcheck's heartbeat, only where it is asked for: wits writes nothing outside its
    # data and cache directories of its own accord.
    alive_file = os.environ.get("WITS_WORKER_ALIVE_FILE")
    alive = Path(alive_file) if alive_file else None
    while not stop.wait(10 if alive else 3600):
        if runner.alive:
            alive.touch()
    runner.stop()
    if publisher:
        publisher.stop()
    engine.dispose()
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
