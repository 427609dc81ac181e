"""The FastAPI application: one router per resource, state built from the settings."""
from __future__ import annotations

from contextlib import asynccontextmanager

from fastapi import FastAPI
from starlette.middleware.gzip import DEFAULT_EXCLUDED_CONTENT_TYPES, GZipMiddleware
from fastapi.staticfiles import StaticFiles

from ..version import __version__
from ..bootstrap import first_start
from .compression import GZIP_LEVEL
from .encoded import GZIP_MIN_BYTES
from ..jobs import preparations
from ..jobs.kinds import KINDS
from ..jobs.runner import JobRunner
from ..plans.running import PlanRunner
from ..terrains.uploads import sweep_incoming
from .warming import Warmer, warming_enabled
from .images import ImageCache
from ..settings import Settings
from ..terrain import published, tilestore
from ..storage import make_engine, migrate, session_factory, startup_lock
from ..storage.db import POOL_CONNECTIONS
from ..storage.notify import Listener, Publisher
from . import errors
from .limits import BodyLimit
from .forwarded import ClientAddress
from .gate import RequestGate
from .startup import Startup
from .openapi import document_errors
from .security import SecurityHeaders
from .presence import Presence
from .following import Accounts
from .live import PlanFeeds, Wakeups
from .routers import auth, docs, events, hazards, health, interchange, plans, rovers, simulation, terrains, users
from .routers import detection
from .routers import repair
from .routers import history
from .routers import jobs
from .routers import tiles
from .routers import drives
from .routers import sequence
from .routers import status
from .routers import calibration


STREAM_CONNECTIONS = 4  # database connections the event streams' reads share (api/live.PlanFeeds)


def create_app(settings: Settings | None = None, announce=print) -> FastAPI:
    settings = settings or Settings.from_env()
    settings.data_dir.mkdir(parents=True, exist_ok=True)
    # The solvers loaded (or compiled) beside the start-up work below; /api/health says "starting" until then.
    startup = Startup().begin()
    sweep_incoming(settings.data_dir)  # what a crash left of half-received uploads
    # Prepared tiles and uploads in object storage (WITS_TILE_STORE); a bucket that cannot be used stops the start.
    published.configure(settings.data_dir, tilestore.parse(settings.tile_store), check=True)
    engine = make_engine(settings.database_url)
    sessions = session_factory(engine)
    # Replicas starting together on a fresh database would race to create the schema and the admin.
    with startup_lock(settings.database_url):
        migrate(settings.database_url)
        first_start(sessions, settings.bootstrap_token, announce, settings.data_dir, settings.demo_plan)

    wakeups = Wakeups()

    @asynccontextmanager
    async def lifespan(_app):
        # Terrains left preparing without a job (recorded before jobs prepared them, or by migration 0003).
        if preparations.resume(sessions, settings.data_dir):
            _app.state.jobs.kick()
        _app.state.jobs.start()
        # On PostgreSQL other server processes' writes arrive by NOTIFY; polling stays as the fallback.
        listener = publisher = None
        if engine.dialect.name == "postgresql":
            publisher = Publisher(settings.database_url).start()
            _app.state.presence.publish_to(publisher.publish)
            listener = Listener(settings.database_url, plan_changed, _app.state.presence.heard,
                                _app.state.accounts.changed).start()
        yield
        _app.state.jobs.stop()
        warmer.stop()
        if listener:
            listener.stop()
            publisher.stop()

    # The schema and its docs page are served by routes of their own, behind authentication like all else.
    app = FastAPI(title="wits", version=__version__, openapi_url=None, docs_url=None, redoc_url=None,
                  lifespan=lifespan)
    app.state.settings = settings
    app.state.startup = startup
    app.state.engine = engine
    app.state.sessions = sessions
    app.state.runner = PlanRunner(settings.data_dir)  # the terrain and simulation caches (api/deps.py Runner)
    app.state.presence = Presence()  # who is on each plan: over the event socket, never stored
    # Long work in the background (jobs/), with this process's terrain and result caches.
    app.state.jobs = JobRunner(sessions, settings.data_dir, KINDS, database_url=settings.database_url,
                               on_change=app.state.presence.job_changed, plans=app.state.runner)
    app.state.images = ImageCache()
    app.state.wakeups = wakeups
    app.state.accounts = Accounts()  # the open sockets of each user, checked again when the account changes
    warmer = Warmer(sessions, app.state.runner, GZIP_MIN_BYTES, on_ready=app.state.presence.simulation_ready)
    warm = warming_enabled()

    def plan_changed(plan_id: int) -> None:
        """A plan changed (committed here, or NOTIFY from another process): wake its sockets here, and
        make its new simulation now if a web-app socket here follows it (they all ask for it at once)."""
        wakeups.notify(plan_id)
        if warm and app.state.presence.followed_here(plan_id):
            warmer.submit(plan_id)

    app.state.plan_changed = plan_changed
    app.state.feeds = PlanFeeds(lambda plan_id, after: events.read_events(sessions, plan_id, after),
                                slots=STREAM_CONNECTIONS)
    errors.install(app)
    document_errors(app)
    app.add_middleware(RequestGate, limit=POOL_CONNECTIONS - STREAM_CONNECTIONS)  # the rest: event streams
    # Outside the gate: a body is read (or a file body counted) before the request takes a slot.
    app.add_middleware(BodyLimit, max_bytes=settings.max_upload_mb * 1024 * 1024,
                       json_bytes=settings.max_json_kb * 1024, timeout_s=settings.body_timeout_s, schema=app.openapi)
    # Large answers compressed for clients that accept gzip, at the level of api/compression.py (the
    # cached simulations and states bring their own gzip). Images are compressed already and float32
    # grids gain little for much CPU: both are sent as they are.
    app.add_middleware(GZipMiddleware, minimum_size=GZIP_MIN_BYTES, compresslevel=GZIP_LEVEL,
                       exclude_content_types=(*DEFAULT_EXCLUDED_CONTENT_TYPES, "application/octet-stream"))
    app.add_middleware(SecurityHeaders)  # also on the body limit's 413
    app.add_middleware(ClientAddress, trusted=settings.trusted_proxies)  # X-Forwarded-* from the proxies only
    for module in (health, auth, users, rovers, terrains, plans, hazards, simulation, interchange, events, docs):
        app.include_router(module.router)
    app.include_router(detection.router)
    app.include_router(repair.router)
    app.include_router(history.router)
    app.include_router(jobs.router)
    app.include_router(tiles.router)
    app.include_router(drives.router)
    app.include_router(sequence.router)
    app.include_router(status.router)
    app.include_router(calibration.router)
    if settings.frontend_dir and (settings.frontend_dir / "index.html").exists():
        # The built single-page app, served by this same server; API routes above take precedence.
        app.mount("/", StaticFiles(directory=settings.frontend_dir, html=True), name="app")
    return app
