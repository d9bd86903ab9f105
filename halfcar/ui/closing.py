"""A sync gunicorn worker closes a finished connection at once, instead of waiting for the client.

After every response gunicorn 27's sync worker half-closes the connection
and then *lingers*: it reads until the client closes its end, for up to
2 s (``gunicorn.util.close_graceful``, after RFC 9112 section 9.6).  The
linger matters when request data is still arriving: closing a socket whose
receive buffer holds unread data sends a reset, and some clients then drop
the end of the response they had not read yet.  But a sync worker serves
one connection at a time, so while it lingers it serves nobody -- one
round trip and the client's own delay per request.  Measured in the
lecture-hall load test (``benchmarks/load.py --think 2 --users 60``): a
worker spent 7 % of its wall time there.

Here the worker lingers only when it must: when the request's body was not
read to its end (a rejected upload, a body the app did not read, a read
that failed), or when data is already waiting in the receive buffer after
the response (a pipelined request).  Otherwise the request has been read
whole, the close is an orderly FIN, and the worker goes on to the next
connection.  (A client that still sends after a ``Connection: close``
answer would get a reset; browsers and HTTP libraries do not.)

Only the sync worker, which serves one connection at a time, is changed:
the per-request note below would be shared between connections in a
threaded worker.  Installed from ``gunicorn.conf.py``: :func:`install` in
``post_worker_init``, :func:`pre_request` and :func:`post_request` as its
hooks.
"""

from __future__ import annotations

import socket
import time
from typing import Any

#: Whether the request just answered had its whole body read (set by the hooks; a sync
#: worker serves one request at a time).
_body_read = False
#: gunicorn's own close, used whenever the request's body may be unread (None: not installed).
_lingering_close: Any = None


def pre_request(worker: Any, req: Any) -> None:
    """gunicorn hook: a request begins, nothing known about its body yet (and gunicorn's debug line)."""
    global _body_read
    worker.log.debug("%s %s", req.method, req.path)  # what gunicorn's default pre_request hook does
    _body_read = False


def post_request(worker: Any, req: Any, environ: Any, resp: Any) -> None:
    """gunicorn hook: note whether the request's body was read to its end (nothing of it left to arrive)."""
    global _body_read
    if _lingering_close is None:  # not a sync worker: gunicorn's close, untouched
        return
    body = getattr(req, "body", None)
    reader = getattr(body, "reader", None)
    _body_read = (body is not None and not getattr(body, "failed", True)
                  and getattr(reader, "length", None) == 0)  # a length-delimited body, all of it consumed


def close(sock: socket.socket, timeout: float = 2.0, max_drain: int = 65536) -> None:
    """Close ``sock`` at once if nothing of the request can still be unread, else as gunicorn does.

    What is already in the receive buffer is read first (without waiting): if
    anything was there, the client is still sending, and gunicorn's
    lingering close takes over.
    """
    global _body_read
    body_read, _body_read = _body_read, False
    if not body_read:
        _lingering_close(sock, timeout, max_drain)
        return
    try:
        try:
            sock.shutdown(socket.SHUT_WR)
        except OSError:
            return
        try:
            sock.setblocking(False)
            data = sock.recv(max_drain)
        except (BlockingIOError, InterruptedError):
            return  # nothing waiting, and nothing more to come: an orderly close
        except OSError:
            return
        if data:  # the client sent more after its request: let it finish, as gunicorn does
            sock.setblocking(True)
            _drain(sock, timeout, max_drain - len(data))
    finally:
        try:
            sock.close()
        except OSError:
            pass


def _drain(sock: socket.socket, timeout: float, budget: int) -> None:
    deadline = time.monotonic() + timeout
    while budget > 0:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return
        try:
            sock.settimeout(remaining)
            data = sock.recv(4096)
        except OSError:  # a timeout among them
            return
        if not data:
            return
        budget -= len(data)


def install(worker: Any) -> bool:
    """In a sync worker's process, make gunicorn close with :func:`close` (idempotent); whether it did."""
    global _lingering_close
    from gunicorn import util
    from gunicorn.workers.sync import SyncWorker

    if not isinstance(worker, SyncWorker):
        return False
    if util.close_graceful is not close:
        _lingering_close = util.close_graceful
        util.close_graceful = close
    return True
