"""object versions: each hazard, and a plan's name/rover, settings and waypoints, carry the revision of
their last change, so that a write is refused only when the same object changed (docs/design.md §8.1)

What changed last before this migration is not recorded per object: every object starts at its
plan's current revision, which is never older than its real last change (a write that saw the plan
at that revision keeps working; one based on an older revision is refused, as before).

Revision ID: 0004
Revises: 0003
"""
from alembic import op
import sqlalchemy as sa


revision = '0004'
down_revision = '0003'
branch_labels = None
depends_on = None

PLAN_COLUMNS = ('version', 'settings_version', 'waypoints_version')


def upgrade() -> None:
    with op.batch_alter_table('plans', schema=None) as batch_op:
        for name in PLAN_COLUMNS:
            batch_op.add_column(sa.Column(name, sa.Integer(), nullable=False, server_default='1'))
    with op.batch_alter_table('hazards', schema=None) as batch_op:
        batch_op.add_column(sa.Column('version', sa.Integer(), nullable=False, server_default='1'))
    plans = sa.table('plans', sa.column('id', sa.Integer), sa.column('revision', sa.Integer),
                     *(sa.column(name, sa.Integer) for name in PLAN_COLUMNS))
    hazards = sa.table('hazards', sa.column('plan_id', sa.Integer), sa.column('version', sa.Integer))
    op.execute(plans.update().values({name: plans.c.revision for name in PLAN_COLUMNS}))
    revision_of_plan = sa.select(plans.c.revision).where(plans.c.id == hazards.c.plan_id).scalar_subquery()
    op.execute(hazards.update().values(version=revision_of_plan))


def downgrade() -> None:
    # Not batch mode: on SQLite it copies the table and drops the old one, and dropping ``plans`` with
    # its foreign keys on cascades to every hazard. ALTER TABLE DROP COLUMN (SQLite 3.35+) keeps the rows.
    op.execute('ALTER TABLE hazards DROP COLUMN version')
    for name in reversed(PLAN_COLUMNS):
        op.execute(f'ALTER TABLE plans DROP COLUMN {name}')
