"""A plan's live event stream (``WS /api/plans/{id}/events``) as a blocking iterator of :class:`Event`."""
from __future__ import annotations

import json
from collections.abc import Callable, Iterator

from websockets.exceptions import ConnectionClosedError, ConnectionClosedOK, InvalidHandshake, WebSocketException
from websockets.sync.client import connect

from ..errors import AuthError, ConnectionFailed, ForbiddenError, NotFoundError
from .models import Event

# The server's refusals: 4000 + the HTTP status (api/routers/events.py).
_REFUSALS = {4401: AuthError, 4403: ForbiddenError, 4404: NotFoundError}


class EventStream(Iterator[Event]):
    """Every change to one plan, in order, as it happens; use as an iterator and close it (or ``with``).

    ``next(stream)`` blocks until the next event; with ``timeout`` set it raises
    :class:`TimeoutError` after that many seconds without one. The iterator ends
    when the server closes the stream normally; a broken connection raises
    :class:`~wits.errors.ConnectionFailed`. ``last_event_id`` is the id to
    resume from (``client.events(plan_id, after=stream.last_event_id)``).
    """

    def __init__(self, url: str, token: str | None, *, after: int | None, timeout: float | None,
                 open_timeout: float, explain: Callable[[], None]):
        query = f"?after={int(after)}" if after is not None else ""
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        self.timeout = timeout
        self.last_event_id = after
        # The same question over HTTP first: a bad token or an unknown plan is its real error at once
        # (the socket says so only in its close frame, after the handshake).
        explain()
        try:
            # Entered as a context manager, as websockets asks, and left in close().
            self._ws = connect(url + query, additional_headers=headers, open_timeout=open_timeout).__enter__()
        except InvalidHandshake:
            raise ForbiddenError(f"the server refused the event stream {url}") from None
        except (OSError, TimeoutError, WebSocketException) as exc:
            raise ConnectionFailed(f"cannot open the event stream {url}: {exc}", field="url") from None

    def __next__(self) -> Event:
        try:
            message = self._ws.recv(timeout=self.timeout)
        except ConnectionClosedOK:
            raise StopIteration from None
        except TimeoutError:
            raise TimeoutError(f"no event within {self.timeout:g} s") from None
        except (OSError, WebSocketException) as exc:
            received = exc.rcvd if isinstance(exc, ConnectionClosedError) else None
            refused = _REFUSALS.get(received.code) if received else None
            if refused:  # e.g. the token was revoked between the check and the handshake
                raise refused(f"the server refused the event stream: {received.reason}") from None
            raise ConnectionFailed(f"the event stream broke off ({exc}); resume with after={self.last_event_id}",
                                   field="url") from None
        event = Event.model_validate(json.loads(message))
        self.last_event_id = event.event_id
        return event

    def close(self) -> None:
        self._ws.close()

    def __enter__(self) -> EventStream:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
