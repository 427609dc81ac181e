"""The PostgreSQL task queue of the jobs (pgqueuer, in the same database): a job is enqueued in the
transaction that stores it, and workers take it with ``FOR UPDATE SKIP LOCKED``, woken by ``NOTIFY``,
with heartbeats: a job whose worker stops beating is picked again (docs/design.md §8.7).

The jobs table keeps what users see (state, progress, result); the queue only says which job to run.
"""
from __future__ import annotations

import asyncio
from datetime import timedelta

from sqlalchemy.engine import make_url

ENTRYPOINT = "wits_job"


def install_sql() -> str:
    """pgqueuer's tables, types, trigger and notify function (what ``pgq install`` runs)."""
    from pgqueuer.adapters.persistence.qb import QueryBuilderEnvironment

    return QueryBuilderEnvironment().build_install_query()


def uninstall_sql() -> str:
    from pgqueuer.adapters.persistence.qb import QueryBuilderEnvironment

    return QueryBuilderEnvironment().build_uninstall_query()


def enqueue(db, job_id: int) -> None:
    """Queue job ``job_id`` in the session's own transaction: it commits with the job's row, or not at all.
    Nothing on SQLite, where the runners take jobs from the jobs table itself."""
    if db.get_bind().dialect.name != "postgresql":
        return
    from pgqueuer.adapters.drivers.psycopg import SyncPsycopgDriver
    from pgqueuer.adapters.persistence.queries import SyncQueries

    class InTransaction(SyncPsycopgDriver):
        # pgqueuer asks its own connections for autocommit (they LISTEN); an enqueue in the caller's
        # transaction is the point of a queue in the same database ("transactional enqueue").
        def __init__(self, connection):
            self._connection = connection

    raw = db.connection().connection.driver_connection
    SyncQueries(InTransaction(raw)).enqueue(ENTRYPOINT, str(job_id).encode())


async def consume(url: str, run_job, heartbeat_s: float, stop: asyncio.Event) -> None:
    """Take queued jobs until ``stop`` is set; each runs as ``run_job(job_id)`` in a thread (one at a time)."""
    import psycopg
    from pgqueuer import PsycopgDriver, Queries, QueueManager

    dsn = make_url(url).set(drivername="postgresql").render_as_string(hide_password=False)
    async with await psycopg.AsyncConnection.connect(dsn, autocommit=True) as connection:
        manager = QueueManager(Queries(PsycopgDriver(connection)))

        @manager.entrypoint(ENTRYPOINT, concurrency_limit=0)
        async def run(job) -> None:
            await asyncio.to_thread(run_job, int(job.payload))

        async def stop_when_asked():
            await stop.wait()
            manager.shutdown.set()

        stopper = asyncio.create_task(stop_when_asked())
        try:
            await manager.run(dequeue_timeout=timedelta(seconds=5), batch_size=1,
                              heartbeat_timeout=timedelta(seconds=heartbeat_s))
        finally:
            stopper.cancel()
