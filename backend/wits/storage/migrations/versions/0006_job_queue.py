"""the jobs' task queue on PostgreSQL: pgqueuer's tables in the same database (nothing on SQLite, where
the runners take jobs from the jobs table)

Revision ID: 0006
Revises: 0005
"""
from alembic import op


revision = '0006'
down_revision = '0005'
branch_labels = None
depends_on = None


def upgrade() -> None:
    if op.get_bind().dialect.name == 'postgresql':
        from wits.storage.job_queue import install_sql

        op.execute(install_sql())


def downgrade() -> None:
    if op.get_bind().dialect.name == 'postgresql':
        from wits.storage.job_queue import uninstall_sql

        op.execute(uninstall_sql())
