"""The jobs that prepare terrain records (docs/design.md §8.7 "A terrain's preparation as a job").

A record's preparation is queued with the record (an upload, a registration), or at a server start
for one left ``preparing`` without a job; what the job does is :mod:`wits.terrains.preparation`.
"""
from __future__ import annotations

from ..storage import jobs as jobs_store
from ..storage import plans as store
from ..terrain.prepare import sweep_partial
from .queue import store_job
from .schema import PrepareTerrainJob


def queue_preparation(db, record, user_id: int | None):
    """The job that prepares a record, stored with it. Never refused for the user's job limit: the
    files are received and checked already, and refusing now would only make them send them again."""
    return store_job(db, PrepareTerrainJob(kind="prepare_terrain", terrain_id=record.id), user_id)


def resume(sessions, data_dir) -> int:
    """At a server start: a job for each record left ``preparing`` without one (made before jobs
    prepared terrains); returns how many. Records with a job are their runners' business."""
    sweep_partial(data_dir)
    with sessions.begin() as db:
        ids = store.preparing_terrain_ids(db)
        have = jobs_store.preparations(db, ids)
        orphans = [store.get_terrain(db, terrain_id) for terrain_id in ids if terrain_id not in have]
        for record in orphans:
            queue_preparation(db, record, record.created_by)
    return len(orphans)
