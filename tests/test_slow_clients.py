"""Slow clients cannot hold the server (issue 23): 30 connections trickling a header, a JSON body or an
upload, one byte every half second, unauthenticated, against a real server with short deadlines
(WITS_HEADER_TIMEOUT_S=2, WITS_BODY_TIMEOUT_S=3). Meanwhile /api/health and an authenticated read
answer (before, 16 slow bodies took every slot of the request gate), and the server closes every slow
connection soon after its deadline (before, never). Waits are generous for a loaded 2-core machine.
"""
import pytest

from server import Server
from slow_clients import SLOW_HEAD, SLOW_LOGIN, SLOW_UPLOAD, SlowClients, answers_within

HEADER_S, BODY_S = 2, 3
CLOSED_WITHIN_S = 25  # deadline + a wide margin; a connection nobody closes stays open for as long as it likes


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    s = Server(tmp_path_factory.mktemp("slow"), WITS_HEADER_TIMEOUT_S=str(HEADER_S), WITS_BODY_TIMEOUT_S=str(BODY_S),
               WITS_DEMO_PLAN="0")
    yield s
    s.stop()


def others_are_served(server):
    assert answers_within(server.url + "/api/health", 10) == 200
    assert answers_within(server.url + "/api/plans", 10, {"Authorization": f"Bearer {server.token}"}) == 200


@pytest.mark.parametrize("start", [SLOW_HEAD, SLOW_LOGIN, SLOW_UPLOAD], ids=["headers", "json-body", "upload"])
def test_slow_clients_are_cut_off_and_never_starve_the_others(server, start):
    slow = SlowClients(server.port, start, count=30, every_s=0.5, for_s=CLOSED_WITHIN_S + 5)
    try:
        assert slow.open_count() == 30
        others_are_served(server)
        assert slow.all_closed_within(CLOSED_WITHIN_S), slow.closed_after
        answered = [a for a in slow.answers if a]
        assert answered and all(a.startswith(b"HTTP/1.1 408 ") for a in answered), answered[:2]
        assert all(b'"too_slow"' in a for a in answered)
    finally:
        slow.stop()
    others_are_served(server)


def test_a_connection_that_sends_nothing_is_closed(server):
    slow = SlowClients(server.port, b"", count=5, for_s=CLOSED_WITHIN_S + 5, trickle=False)  # connect, then silence
    try:
        assert slow.all_closed_within(CLOSED_WITHIN_S), slow.closed_after
    finally:
        slow.stop()


def test_an_oversized_head_is_refused(server):
    import socket

    with socket.create_connection(("127.0.0.1", server.port), timeout=10) as s:
        s.sendall(b"GET /api/health HTTP/1.1\r\nHost: x\r\n" + b"X-Big: " + b"a" * 100_000)
        answer = b""
        while chunk := s.recv(65536):
            answer += chunk
    assert answer.startswith(b"HTTP/1.1 431 ") and b'"field": "headers"' in answer
