"""The server opens its first page once before it listens: the first visitor finds everything computed."""

import pytest

from app import server
from halfcar.cache import ResultCache
from halfcar.ui import compute, ids, state
from halfcar.ui.protocol import DashSession, flask_transport
from halfcar.ui.views.base import restore_all
from halfcar.ui.warm import WARM_VIEWS, warm_page


@pytest.fixture
def counted_cache(tmp_path, monkeypatch):
    """A fresh result cache for the dashboard that counts its misses (computations)."""
    cache = ResultCache(tmp_path / "cache")
    misses = []
    call = cache.call

    def counting(func, *args, **kwargs):
        result, hit = call(func, *args, **kwargs)
        if not hit:
            misses.append(getattr(func, "__name__", repr(func)))
        return result, hit

    monkeypatch.setattr(cache, "call", counting)
    compute.set_cache(cache)
    yield misses
    compute.set_cache(None)


def test_after_the_warm_page_a_first_visitor_computes_nothing(counted_cache):
    warm_page(server)
    assert counted_cache  # it computed the default car's results, in the server ...
    values, _ = state.parse_query("")
    (sw,) = restore_all((state.split(state.assemble(values))["sweep"], "sweep"))
    assert compute.cached_steady_sweep(sw.vehicle, sw.y01, sw.y02, sw.phase) is not None  # ... and in its job
    counted_cache.clear()
    visitor = DashSession(flask_transport(server.test_client()))
    visitor.load()
    # the frequency view is off the first screen, but the status line has its steady onset, from the cache
    status = str(visitor.props[(ids.STATUS_SWEEP, "children")])
    assert "steady onset: ω = " in status and "separation point S" in status
    visitor.set(ids.VISIBLE, "data", {"visible": list(WARM_VIEWS), "stale": list(WARM_VIEWS)})
    assert all(call.status in (200, 204) for call in visitor.calls)
    assert counted_cache == []
    fig = visitor.props[(ids.FIG_FREQ, "figure")]
    assert not fig["layout"]["meta"].get("filling")  # the full frequency response at once


def test_the_warm_page_skips_the_background_job_views():
    assert "bifurcation" not in WARM_VIEWS and "periodicity" not in WARM_VIEWS
    assert {"time", "phase", "freq", "ride", "speed", "liftoff"} <= set(WARM_VIEWS)
