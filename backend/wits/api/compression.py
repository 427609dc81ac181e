"""The content codings of answers: gzip for every client that accepts it, zstd for those that say so.

A cached answer (:class:`~wits.plans.running.EncodedJson`: a simulation, a plan state) keeps its
compressed forms beside its plain ones, so each is compressed once however often it is sent; the
GZip middleware compresses the rest at the same level (``api/app.py``).
"""
from __future__ import annotations

import gzip

from ..plans.running import EncodedJson

# gzip level of every answer. Measured on an 865 kB simulation: level 1 takes 8 ms for 322 kB, level 5
# 32 ms for 297 kB, level 6 50 ms for 295 kB. At 1 the CPU saved outweighs the 8 % more bytes even at
# 10 Mbit/s; a stateless simulate spent 58 % of its CPU in gzip at level 6.
GZIP_LEVEL = 1
# zstd (Content-Encoding: zstd, sent by browsers and by httpx with zstandard installed), level 3: a
# plan's Arrow stream of 361 kB becomes 245 kB in 2.5 ms, where gzip at level 1 takes 8.2 ms for the
# same size; its JSON of 416 kB 154 kB in 3.3 ms (gzip: 163 kB in 4.4 ms).
ZSTD_LEVEL = 3
CODINGS = ("gzip", "zstd")


def compress(data: bytes, coding: str) -> bytes:
    """``data`` in the HTTP content coding ``coding`` ("gzip" or "zstd").

    Examples
    --------
    >>> gzip.decompress(compress(b"wits" * 100, "gzip")) == b"wits" * 100
    True
    """
    if coding == "gzip":
        return gzip.compress(data, compresslevel=GZIP_LEVEL, mtime=0)
    if coding == "zstd":
        import zstandard

        return zstandard.ZstdCompressor(level=ZSTD_LEVEL).compress(data)
    raise ValueError(f"no content coding {coding!r}")


def compressed(answer: EncodedJson, kind: str, coding: str) -> bytes:
    """``answer``'s form ``kind`` ("json", "arrow") in ``coding``, compressed the first time only.

    Examples
    --------
    >>> answer = EncodedJson(json=lambda: b'{"a": 1}', arrow=lambda: b"")
    >>> gzip.decompress(compressed(answer, "json", "gzip")) == answer.body
    True
    >>> compressed(answer, "json", "gzip") is compressed(answer, "json", "gzip")
    True
    """
    if coding not in CODINGS:
        raise ValueError(f"no content coding {coding!r}")
    return answer.kept((kind, coding), lambda: compress(answer.form(kind), coding))
