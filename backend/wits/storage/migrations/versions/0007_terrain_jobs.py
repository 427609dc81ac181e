"""jobs.terrain_id: a terrain's preparation is a job (docs/design.md §8.7)

Revision ID: 0007
Revises: 0006
"""
from alembic import op
import sqlalchemy as sa


revision = '0007'
down_revision = '0006'
branch_labels = None
depends_on = None


def upgrade() -> None:
    # Batch mode on SQLite (a new foreign key needs the table rebuilt there); the jobs table has no
    # dependants, so rebuilding it loses nothing.
    with op.batch_alter_table('jobs') as batch:
        batch.add_column(sa.Column('terrain_id', sa.Integer(), nullable=True))
        batch.create_foreign_key('fk_jobs_terrain_id', 'terrains', ['terrain_id'], ['id'], ondelete='CASCADE')
        batch.create_index('ix_jobs_terrain_id', ['terrain_id'])


def downgrade() -> None:
    with op.batch_alter_table('jobs') as batch:
        batch.drop_index('ix_jobs_terrain_id')
        batch.drop_constraint('fk_jobs_terrain_id', type_='foreignkey')
        batch.drop_column('terrain_id')
