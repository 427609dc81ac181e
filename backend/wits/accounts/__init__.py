"""Accounts: password and token hashing, roles and what each may do (no SQL, no HTTP)."""
from .roles import ROLES, at_least, role_rank
from .secrets import hash_password, hash_token, needs_rehash, new_secret, verify_password

__all__ = ["ROLES", "at_least", "role_rank", "hash_password", "verify_password", "needs_rehash", "hash_token",
           "new_secret"]
