"""Answers that are already encoded: a cached simulation or plan state goes out as its bytes, and as its
cached gzip to a client that accepts gzip, so that nothing is encoded or compressed per request."""
from __future__ import annotations

from fastapi import Request, Response

from ..plans.running import EncodedJson

GZIP_MIN_BYTES = 4096  # smaller answers are not worth compressing (the GZip middleware's threshold too)


def accepts_gzip(request: Request) -> bool:
    return "gzip" in request.headers.get("accept-encoding", "")


def encoded_json(request: Request, answer: EncodedJson) -> Response:
    """``answer`` as ``application/json``, gzip-compressed when the client accepts it and it is big enough.

    The GZip middleware passes an answer that already has a ``Content-Encoding`` through untouched.
    """
    if len(answer.body) >= GZIP_MIN_BYTES and accepts_gzip(request):
        return Response(answer.gzipped, media_type="application/json",
                        headers={"Content-Encoding": "gzip", "Vary": "Accept-Encoding"})
    return Response(answer.body, media_type="application/json")
