"""api_tokens.expires_at and .prefix: tokens with an expiry, recognisable by their first characters

Revision ID: 0008
Revises: 0007
"""
from alembic import op
import sqlalchemy as sa


revision = '0008'
down_revision = '0007'
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.add_column('api_tokens', sa.Column('expires_at', sa.DateTime(timezone=True), nullable=True))
    # The first characters of the secret, kept to tell tokens apart in a list ("wits_3fQ…"); empty for
    # the tokens made before, whose secrets were never stored.
    op.add_column('api_tokens', sa.Column('prefix', sa.String(length=16), nullable=False, server_default=''))


def downgrade() -> None:
    op.drop_column('api_tokens', 'prefix')
    op.drop_column('api_tokens', 'expires_at')
