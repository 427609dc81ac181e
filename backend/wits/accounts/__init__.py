"""Accounts: password and token hashing, roles and what each may do (no SQL, no HTTP)."""
from .roles import ROLES, at_least, role_rank
from .secrets import TOKEN_PREFIX, hash_password, hash_token, needs_rehash, new_api_token, new_secret, verify_password

__all__ = ["ROLES", "TOKEN_PREFIX", "at_least", "role_rank", "hash_password", "verify_password", "needs_rehash",
           "hash_token", "new_api_token", "new_secret"]
