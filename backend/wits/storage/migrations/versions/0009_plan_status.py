"""plans.status with its approval and sending: draft -> approved -> sent -> executed (docs/approval.md)

Existing plans are drafts: nothing approved them. Who approved is a username, like the authors of
hazards and of the change log (accounts are disabled, never deleted or renamed), and not a foreign
key: adding one to plans on SQLite needs the table rebuilt, and with foreign keys on, dropping the
old table deletes every hazard, member, event and job of every plan (ON DELETE CASCADE). Plain
columns are added and dropped in place on both backends.

Revision ID: 0009
Revises: 0008
"""
from alembic import op
import sqlalchemy as sa


revision = '0009'
down_revision = '0008'
branch_labels = None
depends_on = None


def columns() -> list[sa.Column]:
    return [
        sa.Column('status', sa.String(length=16), nullable=False, server_default='draft'),
        sa.Column('approved_revision', sa.Integer(), nullable=True),
        sa.Column('approved_by', sa.String(length=64), nullable=True),
        sa.Column('approved_at', sa.DateTime(timezone=True), nullable=True),
        sa.Column('sent_revision', sa.Integer(), nullable=True),
        sa.Column('sent_at', sa.DateTime(timezone=True), nullable=True),
        sa.Column('sent_job_id', sa.Integer(), nullable=True),
        sa.Column('executed_at', sa.DateTime(timezone=True), nullable=True),
    ]


def upgrade() -> None:
    for column in columns():
        op.add_column('plans', column)


def downgrade() -> None:
    for column in reversed(columns()):
        op.drop_column('plans', column.name)
