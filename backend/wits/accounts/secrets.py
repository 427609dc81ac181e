"""Hashing: argon2id for passwords (slow and memory-hard on purpose), SHA-256 for random tokens.

Passwords hashed before argon2 (``scrypt$N$r$p$salt$hash``) still verify;
:func:`needs_rehash` says so, and the login replaces them with argon2id.
"""
from __future__ import annotations

import base64
import hashlib
import hmac
import secrets
import threading

from argon2 import PasswordHasher, Type
from argon2.exceptions import InvalidHashError, VerificationError, VerifyMismatchError

# argon2id at OWASP's recommended minimum (t=2 passes over 19 MiB, 1 lane): ~40 ms a check here, what
# the scrypt it replaces cost. The parameters are written into every hash, so raising them later still
# verifies the old hashes, and needs_rehash() upgrades those at their next login.
TIME_COST = 2
MEMORY_KIB = 19 * 1024
PARALLELISM = 1
_HASHER = PasswordHasher(time_cost=TIME_COST, memory_cost=MEMORY_KIB, parallelism=PARALLELISM, hash_len=32,
                         salt_len=16, type=Type.ID)
# At most this many checks at once per process: a flood of logins queues instead of taking 19 MiB each.
_AT_ONCE = threading.BoundedSemaphore(4)


def new_secret(nbytes: int = 32) -> str:
    """A URL-safe random secret (API token, session id, generated password) that starts with a letter or digit.

    A secret starting with ``-`` would be read as an option by every command line that takes it
    (``wits plan import --token -sM_x`` fails in argparse), so such draws are discarded; that costs
    less than one bit of the ``8 * nbytes`` bits of entropy.

    Examples
    --------
    >>> s = new_secret()
    >>> len(s), s[0].isalnum()
    (43, True)
    """
    while True:
        secret = secrets.token_urlsafe(nbytes)
        if secret[0].isalnum():
            return secret


TOKEN_PREFIX = "wits_"
_BASE62 = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"


def new_api_token(length: int = 40) -> str:
    """An API token: ``wits_`` and ``length`` base62 characters (238 bits at 40).

    The fixed prefix lets secret scanners find a leaked token (and people tell it from a password);
    base62 never starts with ``-``, which a command line would take for an option.

    Examples
    --------
    >>> t = new_api_token()
    >>> t.startswith("wits_"), len(t), t[5:].isalnum()
    (True, 45, True)
    """
    return TOKEN_PREFIX + "".join(secrets.choice(_BASE62) for _ in range(length))


def hash_password(password: str) -> str:
    """The argon2id hash of ``password`` in PHC format (``$argon2id$v=19$m=…,t=…,p=…$salt$hash``).

    Examples
    --------
    >>> h = hash_password("correct horse")
    >>> h.startswith("$argon2id$"), verify_password("correct horse", h), verify_password("wrong", h)
    (True, True, False)
    """
    with _AT_ONCE:
        return _HASHER.hash(password)


def verify_password(password: str, stored: str) -> bool:
    """True if ``password`` matches ``stored`` (an argon2 hash, or a legacy scrypt one); never raises."""
    if stored.startswith("scrypt$"):
        return _verify_scrypt(password, stored)
    try:
        with _AT_ONCE:
            return _HASHER.verify(stored, password)
    except (VerifyMismatchError, VerificationError, InvalidHashError):
        return False


def needs_rehash(stored: str) -> bool:
    """True if ``stored`` is not argon2id with today's parameters (to be replaced at the next login).

    Examples
    --------
    >>> needs_rehash(hash_password("x")), needs_rehash("scrypt$16384$8$1$AAAA$AAAA")
    (False, True)
    """
    if not stored.startswith("$argon2"):
        return True
    try:
        return _HASHER.check_needs_rehash(stored)
    except InvalidHashError:
        return True


def _verify_scrypt(password: str, stored: str) -> bool:
    """The hashes of wits before argon2: ``scrypt$N$r$p$salt$hash``, base64 salt and hash, 32-byte key."""
    try:
        _, n, r, p, salt, digest = stored.split("$")
        with _AT_ONCE:
            got = hashlib.scrypt(password.encode(), salt=base64.b64decode(salt), n=int(n), r=int(r), p=int(p),
                                 dklen=32)
    except (ValueError, TypeError):
        return False
    return hmac.compare_digest(got, base64.b64decode(digest))


def hash_token(token: str) -> str:
    """SHA-256 hex of a token: what the database keeps instead of the token."""
    return hashlib.sha256(token.encode()).hexdigest()
