"""Open the first page once inside the server, before it listens, so that no visitor pays a cold process.

A fresh process answers its first page slowly even with every kernel
compiled: the first figure of each kind, the first JSON encoding, the lazy
imports, and the default car's results, not yet in the result cache.  The
class's first visitor paid 4-5 s for that.  :func:`warm_page` opens the page
through Dash's own protocol (:mod:`.protocol`, a Flask test client: no
socket) with the views a browser shows without background jobs on screen,
and follows every callback as the browser would, the frequency view's fill
(a background job) included: it waits for the job when jobs run in local
processes (with Celery the job is left to the workers, which may not be up
yet).  Afterwards the default car's results are in the cache and every code
path of a first page has run.
"""

from __future__ import annotations

import time

from ..cache import shared_url
from . import ids
from .protocol import DashSession, flask_transport

__all__ = ["WARM_VIEWS", "warm_page"]

#: The views opened: every one that computes in its request (the background-job views compute on Compute).
WARM_VIEWS = tuple(key for key in ids.VIEWS if key not in ("bifurcation", "periodicity"))
#: The longest wait for the page's background jobs [s] (the default car's steady state: ~1 s).
JOB_TIMEOUT = 120.0


def warm_page(server, views: tuple[str, ...] = WARM_VIEWS) -> float:
    """Load the page once through ``server`` (the app's Flask server) with ``views`` on screen.

    Returns the seconds it took.  Raises AssertionError if a request of the
    page fails (then the server is not fit to listen).
    """
    start = time.perf_counter()
    session = DashSession(flask_transport(server.test_client()))
    session.load()
    session.show(views)  # as a page scrolled over every view: those not in the first screen are drawn now
    if shared_url() is None and not session.wait(timeout=JOB_TIMEOUT):
        raise AssertionError(f"warming the page: a background job took longer than {JOB_TIMEOUT:g} s")
    failed = [r for r in session.calls if r.status not in (200, 204)]
    if failed:
        raise AssertionError(f"warming the page: {len(failed)} of {len(session.calls)} requests failed "
                             f"(first: HTTP {failed[0].status})")
    return time.perf_counter() - start
