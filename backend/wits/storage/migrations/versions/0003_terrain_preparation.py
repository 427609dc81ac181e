"""terrain preparation: status, progress, error and content version of every terrain

Existing terrains have no prepared tile files yet: they are marked preparing (the server's worker
prepares them at start) with the version their parameters or stored files give.

Revision ID: 0003
Revises: 0002
"""
from alembic import op
import sqlalchemy as sa


revision = '0003'
down_revision = '0002'
branch_labels = None
depends_on = None


def upgrade() -> None:
    from wits.terrains.versions import record_version  # the same rule as new terrains get

    with op.batch_alter_table('terrains', schema=None) as batch_op:
        batch_op.add_column(sa.Column('status', sa.String(length=16), nullable=False, server_default='preparing'))
        batch_op.add_column(sa.Column('progress', sa.Float(), nullable=False, server_default='0'))
        batch_op.add_column(sa.Column('error', sa.Text(), nullable=True))
        batch_op.add_column(sa.Column('version', sa.String(length=16), nullable=False, server_default=''))
    terrains = sa.table('terrains', sa.column('id', sa.Integer), sa.column('kind', sa.String),
                        sa.column('params', sa.JSON), sa.column('dem_file', sa.String),
                        sa.column('ortho_file', sa.String), sa.column('version', sa.String))
    bind = op.get_bind()
    for row in bind.execute(sa.select(terrains)).mappings().all():
        version = record_version(row['kind'], row['params'] or {}, row['dem_file'], row['ortho_file'])
        bind.execute(terrains.update().where(terrains.c.id == row['id']).values(version=version))


def downgrade() -> None:
    with op.batch_alter_table('terrains', schema=None) as batch_op:
        batch_op.drop_column('version')
        batch_op.drop_column('error')
        batch_op.drop_column('progress')
        batch_op.drop_column('status')
