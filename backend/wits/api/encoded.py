"""Answers that are already encoded: a cached simulation or plan state goes out as its bytes, in the form
the client asked for (JSON by default, the Arrow stream of its columns with ``Accept:
application/vnd.apache.arrow.stream``), compressed with zstd or gzip when it accepts one (zstd
first: the same size for a third of the CPU), each form made once."""
from __future__ import annotations

from fastapi import Request, Response

from ..plans.columnar import MEDIA_TYPE as ARROW
from ..plans.running import EncodedJson
from .compression import compressed

GZIP_MIN_BYTES = 4096  # smaller answers are not worth compressing (the GZip middleware's threshold too)

# For the OpenAPI document: the same answer as JSON (the route's model) or as an Arrow stream.
ARROW_TOO = {200: {"content": {ARROW: {"schema": {"type": "string", "format": "binary", "description": (
    "the same answer with its sample columns as an Apache Arrow IPC stream: one record batch, the rest of "
    "the JSON document in the schema metadata 'wits:document' (docs/design.md §8.4)")}}}}}


def coding_for(request: Request) -> str | None:
    """The content coding to send: zstd if the client accepts it, else gzip, else None.

    Examples
    --------
    >>> from starlette.requests import Request
    >>> ask = lambda value: Request({"type": "http", "headers": [(b"accept-encoding", value.encode())]})
    >>> coding_for(ask("gzip, deflate, br, zstd")), coding_for(ask("gzip")), coding_for(ask("zstd;q=0, gzip"))
    ('zstd', 'gzip', 'gzip')
    >>> coding_for(ask("identity")) is None
    True
    """
    accepted = set()
    for item in request.headers.get("accept-encoding", "").split(","):
        name, _, params = item.strip().partition(";")
        q = params.strip().removeprefix("q=") if params.strip().startswith("q=") else "1"
        try:
            if float(q) > 0:
                accepted.add(name.strip().lower())
        except ValueError:
            continue
    return next((c for c in ("zstd", "gzip") if c in accepted), None)


def wants_arrow(request: Request) -> bool:
    return ARROW in request.headers.get("accept", "")


def encoded_json(request: Request, answer: EncodedJson) -> Response:
    """``answer`` as JSON or as its Arrow stream (by ``Accept``), gzip-compressed when the client accepts it
    and it is big enough.

    The GZip middleware passes an answer that already has a ``Content-Encoding`` through untouched.
    """
    kind, media = ("arrow", ARROW) if wants_arrow(request) else ("json", "application/json")
    headers = {"Vary": "Accept, Accept-Encoding"}
    body = answer.form(kind)
    coding = coding_for(request)
    if len(body) >= GZIP_MIN_BYTES and coding:
        body = compressed(answer, kind, coding)
        headers["Content-Encoding"] = coding
    return Response(body, media_type=media, headers=headers)
