"""A plan's live event stream (``WS /api/plans/{id}/events``) as a blocking iterator of :class:`Event`."""
from __future__ import annotations

import json
from collections.abc import Callable, Iterator

from websockets.exceptions import ConnectionClosedOK, InvalidHandshake, WebSocketException
from websockets.sync.client import connect

from ..errors import ConnectionFailed, ForbiddenError
from .models import Event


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
        try:
            # Entered as a context manager, as websockets asks, and left in close().
            self._ws = connect(url + query, additional_headers=headers, open_timeout=open_timeout).__enter__()
        except InvalidHandshake:
            # The server refuses a socket before accepting it, and the handshake cannot
            # carry why; the same question over HTTP answers with the real error.
            explain()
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
