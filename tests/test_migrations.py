"""Alembic: the migrations build exactly the tables the models declare, and 0004 gives every existing
object a version (its plan's revision), on a real SQLite file."""
from pathlib import Path

import sqlalchemy as sa
from alembic import command
from alembic.autogenerate import compare_metadata
from alembic.config import Config
from alembic.migration import MigrationContext

import wits.storage.db as db
from wits.storage.models import Base


def config(url: str) -> Config:
    cfg = Config()
    cfg.set_main_option("script_location", str(Path(db.__file__).parent / "migrations"))
    cfg.set_main_option("sqlalchemy.url", url)
    return cfg


def test_the_migrations_build_the_tables_the_models_declare(tmp_path):
    url = f"sqlite:///{tmp_path / 'head.db'}"
    db.migrate(url)
    engine = sa.create_engine(url)
    with engine.connect() as conn:
        differences = compare_metadata(MigrationContext.configure(conn), Base.metadata)
    engine.dispose()
    # Columns, tables and indexes; server defaults and type spellings are the migrations' own business.
    structural = [d for d in differences if isinstance(d, tuple) and d[0].startswith(("add_", "remove_"))]
    assert structural == []


def test_object_versions_start_at_their_plans_revision(tmp_path):
    url = f"sqlite:///{tmp_path / 'old.db'}"
    command.upgrade(config(url), "0003")
    engine = sa.create_engine(url)
    now = "2026-01-01 00:00:00"
    with engine.begin() as conn:
        conn.execute(sa.text("INSERT INTO terrains (id, name, kind, params, info, created_at, status, progress, "
                             "version) VALUES (1, 't', 'synthetic', '{}', '{}', :now, 'ready', 1, 'v')"), {"now": now})
        for pid, revision in ((1, 7), (2, 1)):
            conn.execute(sa.text("INSERT INTO plans (id, name, terrain_id, rover, settings, waypoints, revision, "
                                 "created_at, updated_at) VALUES (:id, 'p', 1, '{}', '{}', '[]', :rev, :now, :now)"),
                         {"id": pid, "rev": revision, "now": now})
        for hid, pid in ((1, 1), (2, 1), (3, 2)):
            conn.execute(sa.text("INSERT INTO hazards (id, plan_id, x, y, radius, comment, source, author, "
                                 "created_at, updated_at) VALUES (:id, :pid, 1, 2, 1, '', 'manual', 'a', :now, :now)"),
                         {"id": hid, "pid": pid, "now": now})
    engine.dispose()
    db.migrate(url)
    engine = sa.create_engine(url)
    with engine.connect() as conn:
        plans = conn.execute(sa.text("SELECT id, version, settings_version, waypoints_version FROM plans "
                                     "ORDER BY id")).all()
        hazards = conn.execute(sa.text("SELECT id, version FROM hazards ORDER BY id")).all()
    engine.dispose()
    assert [tuple(p) for p in plans] == [(1, 7, 7, 7), (2, 1, 1, 1)]
    assert [tuple(h) for h in hazards] == [(1, 7), (2, 7), (3, 1)]
    command.downgrade(config(url), "0003")  # and back: the columns go, the rows stay
    engine = sa.create_engine(url)
    with engine.connect() as conn:
        assert "version" not in {c["name"] for c in sa.inspect(conn).get_columns("hazards")}
        assert conn.execute(sa.text("SELECT count(*) FROM hazards")).scalar() == 3
    engine.dispose()


def test_the_head_revision_the_start_up_skips_alembic_for_is_alembics_head(tmp_path):
    """A server start on a database at ``HEAD_REVISION`` does not run Alembic: that constant must be the
    newest migration, or a new migration would never run on an existing database."""
    from alembic.script import ScriptDirectory

    assert db.HEAD_REVISION == ScriptDirectory.from_config(config("sqlite://")).get_current_head()
    url = f"sqlite:///{tmp_path / 'old.db'}"
    command.upgrade(config(url), "0009")
    assert db.revision_of(url) == "0009"
    db.migrate(url)  # not at the head: Alembic runs
    assert db.revision_of(url) == db.HEAD_REVISION

