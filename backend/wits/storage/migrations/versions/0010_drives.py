"""drives: a plan's executed drives, their telemetry as columns (docs/telemetry.md)

Who stored a drive is a username, like the authors of hazards and events and the approver of 0009
(accounts are disabled, never deleted or renamed). The columns are one Arrow IPC stream per drive.

Revision ID: 0010
Revises: 0009
"""
from alembic import op
import sqlalchemy as sa


revision = '0010'
down_revision = '0009'
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        'drives',
        sa.Column('id', sa.Integer(), primary_key=True),
        sa.Column('plan_id', sa.Integer(), sa.ForeignKey('plans.id', ondelete='CASCADE'), nullable=False),
        sa.Column('plan_revision', sa.Integer(), nullable=False),
        sa.Column('name', sa.String(length=200), nullable=False),
        sa.Column('sol', sa.Integer(), nullable=True),
        sa.Column('source', sa.String(length=64), nullable=False),
        sa.Column('format', sa.String(length=16), nullable=False),
        sa.Column('samples', sa.Integer(), nullable=False),
        sa.Column('duration_s', sa.Float(), nullable=False),
        sa.Column('distance_m', sa.Float(), nullable=False),
        sa.Column('summary', sa.JSON(), nullable=False),
        sa.Column('columns', sa.LargeBinary(), nullable=False),
        sa.Column('created_by', sa.String(length=64), nullable=False),
        sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    )
    op.create_index('ix_drives_plan_id', 'drives', ['plan_id'])


def downgrade() -> None:
    op.drop_index('ix_drives_plan_id', table_name='drives')
    op.drop_table('drives')
