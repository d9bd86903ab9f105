"""A sync worker's close: at once when the request was read to its end, else lingering as gunicorn does."""

import socket
import time
from types import SimpleNamespace

import pytest
from gunicorn.http.body import Body, LengthReader

from halfcar.ui import closing

RESPONSE = b"HTTP/1.1 200 OK\r\nContent-Length: 2\r\nConnection: close\r\n\r\nok"
WORKER = SimpleNamespace(log=SimpleNamespace(debug=lambda *args: None))


def _request(remaining: int, failed: bool = False):
    body = Body(LengthReader(None, remaining))
    body.failed = failed
    return SimpleNamespace(body=body, method="POST", path="/_dash-update-component")


@pytest.fixture
def lingering(monkeypatch):
    calls = []
    def close(sock, timeout, max_drain):
        calls.append(1)
        sock.close()

    monkeypatch.setattr(closing, "_lingering_close", close)
    return calls


def _answered(req, *, extra: bytes = b"", timeout: float = 2.0):
    """Answer on a socket pair whose client end stays open: (seconds the close took, what the client got)."""
    server, client = socket.socketpair()
    with client:
        if extra:
            client.sendall(extra)
            time.sleep(0.05)
        closing.pre_request(WORKER, req)
        server.sendall(RESPONSE)
        closing.post_request(WORKER, req, {}, None)
        start = time.monotonic()
        closing.close(server, timeout=timeout)
        took = time.monotonic() - start
        got = b""
        while chunk := client.recv(4096):
            got += chunk
        return took, got


def test_a_request_read_to_its_end_is_closed_at_once(lingering):
    took, got = _answered(_request(0))
    assert got == RESPONSE and took < 0.1 and not lingering  # the client never closed its end


@pytest.mark.parametrize("req", [_request(10), _request(0, failed=True),
                                 SimpleNamespace(method="GET", path="/")])
def test_a_body_that_may_be_unread_gets_gunicorns_lingering_close(lingering, req):
    _, got = _answered(req)
    assert got == RESPONSE and lingering == [1]


def test_data_waiting_after_the_response_is_drained_before_the_close(lingering):
    took, got = _answered(_request(0), extra=b"GET / HTTP/1.1\r\n\r\n", timeout=0.3)
    assert got == RESPONSE and 0.25 < took < 1.0  # it waited for the client to finish (here: its timeout)


def test_a_request_that_never_reached_post_request_lingers(lingering):
    server, client = socket.socketpair()
    with client:
        closing.pre_request(WORKER, _request(0))  # begun, then failed before the app answered
        closing.close(server)
    assert lingering == [1]


def test_installed_in_sync_workers_only_and_idempotent(monkeypatch):
    from gunicorn import util
    from gunicorn.workers.gthread import ThreadWorker
    from gunicorn.workers.sync import SyncWorker

    original = util.close_graceful
    monkeypatch.setattr(closing, "_lingering_close", None)
    try:
        assert not closing.install(object.__new__(ThreadWorker))  # threads would share the per-request note
        assert util.close_graceful is original and closing._lingering_close is None
        sync = object.__new__(SyncWorker)
        assert closing.install(sync) and closing.install(sync)
        assert util.close_graceful is closing.close and closing._lingering_close is original
    finally:
        util.close_graceful = original


def test_hooks_do_nothing_where_not_installed(monkeypatch):
    monkeypatch.setattr(closing, "_lingering_close", None)
    closing.pre_request(WORKER, _request(0))
    closing.post_request(WORKER, _request(0), {}, None)
    assert closing._body_read is False


def test_hooks_are_per_request(lingering):
    closing.post_request(WORKER, _request(0), {}, None)
    assert closing._body_read is True
    closing.pre_request(WORKER, _request(10))  # the next request starts unknown
    assert closing._body_read is False
