"""The frequency view's two steps: a quick answer to a new car, then the steady state (views/freq.py).

The oracles are the analysis functions called here on their own: the linear
response in closed form (:func:`halfcar.linear_response`), the window sweep's
separation point (:func:`halfcar.sweep`) and the steady sweep
(:func:`halfcar.steady_sweep`), drawn by the figure builder itself.  Every
test has a cache of its own: what the first answer draws depends on what the
cache holds.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from dash import html, no_update
from dash._utils import to_json
from slotholders import holding_slots, job_pid

import halfcar
from halfcar.cache import ResultCache
from halfcar.figures import FREQ_OMEGA_SHAPES, PRESENTATION
from halfcar.figures.steady import steady_response_figure
from halfcar.ui import baseline, compute, ids, state, views
from halfcar.ui import callbacks as cb
from halfcar.ui.background import jobs_directory
from halfcar.ui.protocol import DashSession, flask_transport
from halfcar.ui.slots import slot_count
from halfcar.ui.views.freq import fill_request, freq_fill, freq_view
from halfcar.ui.views.jobs import JOB_NICE

LINEAR = "linear (wheels on the road)"
NOTE = "Steady state with lift-off: computing…"
ON_SCREEN = {"visible": ["freq"], "stale": []}


@pytest.fixture(autouse=True)
def private_cache(tmp_path):
    compute.set_cache(ResultCache(tmp_path / "cache"))
    baseline._recalled.clear()  # the baseline's results kept in memory by other tests
    yield
    compute.set_cache(None)
    baseline._recalled.clear()


def _text(component) -> str:
    if component is None:
        return ""
    if isinstance(component, str | int | float):
        return str(component)
    if isinstance(component, list | tuple):
        return " ".join(_text(c) for c in component)
    return _text(getattr(component, "children", None))


def _change(query: str, control: str, value, base: str | None = None, visible=ON_SCREEN) -> dict:
    """The state callback's answer to moving ``control`` to ``value`` on the page of ``query``."""
    first = cb.sync_state(None, query, {}, None)
    widgets = dict(first["controls"])
    widgets[control] = value
    out = cb.sync_state(control, query, widgets, first["store"], None, first["mode"], base)
    drawn = cb.state_views(out["_values"], out["_subs"], out["_old"], visible, out["_mode"], False, base,
                           out["_base_changed"])
    return {"out": out, "drawn": drawn, "subs": out["_subs"], "store": out["store"],
            "expected": views.view_tokens(out["_subs"], out["_mode"]["key"],
                                          b.token if (b := baseline.baseline_of(base)) else None)["freq"]}


def _names(fig) -> set[str]:
    return {t.name for t in fig.data}


def _notes(fig) -> str:
    return " ".join(a.text or "" for a in fig.layout.annotations)


def _lines_at(fig, omega: float) -> list:
    return [s for s in fig.layout.shapes if s.type == "line" and s.x0 == pytest.approx(omega)]


def test_a_new_car_is_answered_at_once_with_the_linear_response_S_and_a_note():
    got = _change("?y0=0.1&omega=20", ids.K, 10500.0)
    fig, status, request = (got["drawn"][k] for k in ("freq", "status_sweep", "freq_fill"))
    store, sweep = got["store"], state.restore(got["subs"]["sweep"], "sweep")
    assert fig.layout.meta["token"] == got["expected"] and fig.layout.meta["filling"] is True
    assert request["token"] == got["expected"] and request["window"] is False
    # the linear response in closed form, per panel, and nothing of the steady state
    assert _names(fig) == {LINEAR} and len(fig.data) == 4 and all(t.type == "scatter" for t in fig.data)
    grid = compute.omega_grid()
    oracle = halfcar.linear_response(sweep.vehicle, grid, 0.1, 0.1).amplitude / 0.1
    for i, trace in enumerate(fig.data):
        np.testing.assert_array_equal(trace.x, grid.astype(np.float32))
        ratio = np.degrees(oracle[:, i]) if i == 1 else oracle[:, i]  # roll in degrees per metre
        np.testing.assert_allclose(np.asarray(trace.y, float), ratio, rtol=1e-6)
    assert NOTE in _notes(fig) and "steady state with lift-off: computing…" in fig.layout.title.subtitle.text
    # S (the window sweep's, computed here on its own) and the current omega are marked
    S = halfcar.sweep(sweep.vehicle, 0.1, omega=grid).separation_omega
    assert S is not None and len(_lines_at(fig, S)) == 4 and len(_lines_at(fig, 20.0)) == 4
    assert all(fig.layout.shapes[i].x0 == 20.0 for i in FREQ_OMEGA_SHAPES)
    assert f"ω = {S:.1f} rad/s" in _text(status)
    assert "steady state with lift-off: computing…" in _text(status) and "steady onset" not in _text(status)
    # and the answer computed no steady state
    assert compute.cached_steady_sweep(sweep.vehicle, 0.1, 0.1) is None
    assert store["vehicle"]["k"] == 10500.0


def test_the_fill_is_the_steady_response_of_that_car():
    got = _change("?y0=0.1&omega=20", ids.K, 10500.0)
    request, subs = got["drawn"]["freq_fill"], got["subs"]
    sweep = state.restore(subs["sweep"], "sweep")
    filled = freq_fill(request, subs["sweep"], subs["point"], got["out"]["_mode"], False)
    grid = compute.omega_grid()
    steady = halfcar.steady_sweep(sweep.vehicle, 0.1, omega=grid)  # on its own, not through the cache
    S = halfcar.sweep(sweep.vehicle, 0.1, omega=grid).separation_omega
    oracle = steady_response_figure(steady, None, sweep.vehicle, 20.0, separation=S)
    oracle.layout.meta = {"token": got["expected"]}
    assert to_json(filled["figure"]) == to_json(oracle)
    assert "filling" not in filled["figure"].layout.meta and NOTE not in _notes(filled["figure"])
    assert {"steady state, period 1", "period-1 orbit, unstable"} <= _names(filled["figure"])
    text = _text(filled["status"])
    assert f"steady onset: ω = {steady.steady_onset:.1f} rad/s" in text and "computing" not in text
    assert f"ω = {S:.1f} rad/s" in text
    # what the page needs to tell it is still wanted (assets/freqfill.js)
    point = subs["point"]["token"]
    assert filled["token"] == request["token"] == filled["head"] + point + filled["tail"]
    assert filled["head"] == subs["sweep"]["token"] + ":" and filled["tail"] == "|n"
    assert filled["window"] is False and filled["omega_shapes"] == list(FREQ_OMEGA_SHAPES)


def test_a_fill_for_stores_that_moved_on_is_dropped_and_computes_nothing():
    got = _change("?y0=0.1&omega=20", ids.K, 10500.0)
    request, mode = got["drawn"]["freq_fill"], got["out"]["_mode"]
    newer = _change("?y0=0.1&omega=20", ids.K, 11000.0)["subs"]  # the slider moved again
    assert freq_fill(request, newer["sweep"], newer["point"], mode, False) is no_update
    sub = got["subs"]
    moved = _change("?y0=0.1&omega=20&k=10500", ids.OMEGA, 30.0)["subs"]["point"]
    assert freq_fill(request, sub["sweep"], moved, mode, False) is no_update  # another point
    assert freq_fill(request, sub["sweep"], sub["point"], {"present": True}, False) is no_update  # mode
    assert freq_fill(request, sub["sweep"], sub["point"], mode, ["on"]) is no_update  # overlay
    for forged in (None, "x", 5, {}, {"token": 5}, {"token": "x"}, [request]):
        assert freq_fill(forged, sub["sweep"], sub["point"], mode, False) is no_update
    assert freq_fill(request, {"vehicle": "x"}, sub["point"], mode, False) is no_update
    vehicle = state.restore(sub["sweep"], "sweep").vehicle
    assert compute.cached_steady_sweep(vehicle, 0.1, 0.1) is None  # none of these computed it


def test_a_car_in_the_cache_is_drawn_in_full_in_the_first_answer():
    got = _change("?y0=0.1&omega=20", ids.K, 10500.0)
    subs = got["subs"]
    filled = freq_fill(got["drawn"]["freq_fill"], subs["sweep"], subs["point"], got["out"]["_mode"], False)
    again = _change("?y0=0.1&omega=20", ids.K, 10500.0)  # the same car again: in the cache now
    fig = again["drawn"]["freq"]
    assert again["drawn"]["freq_fill"] is no_update  # nothing to follow
    assert "filling" not in fig.layout.meta and to_json(fig) == to_json(filled["figure"])
    assert "steady onset" in _text(again["drawn"]["status_sweep"])


def test_omega_alone_moves_the_lines_of_a_quick_figure_and_keeps_it_quick():
    got = _change("?y0=0.1&omega=20&k=10500", ids.OMEGA, 30.0)  # fresh on screen: a patch
    patch = got["drawn"]["freq"]
    ops = {tuple(op["location"]): op["params"]["value"] for op in patch.to_plotly_json()["operations"]}
    assert ops[("layout", "meta", "token")] == got["expected"]
    assert all(ops[("layout", "shapes", i, "x0")] == 30.0 for i in FREQ_OMEGA_SHAPES)
    assert not any(loc[:3] == ("layout", "meta", "filling") or loc == ("layout", "meta") for loc in ops)
    assert got["drawn"]["freq_fill"] is no_update
    stale = _change("?y0=0.1&omega=20&k=10500", ids.OMEGA, 30.0, visible={"visible": ["freq"],
                                                                          "stale": ["freq"]})
    assert stale["drawn"]["freq"].layout.meta["filling"] is True  # drawn anew: quick, and a request
    assert stale["drawn"]["freq_fill"]["token"] == stale["expected"]


def test_off_screen_the_status_alone_and_no_request():
    got = _change("?y0=0.1&omega=20", ids.K, 10500.0, visible={"visible": ["time"], "stale": []})
    assert got["drawn"]["freq"] is no_update and got["drawn"]["freq_fill"] is no_update
    assert "separation point S" in _text(got["drawn"]["status_sweep"])


def test_what_the_cache_has_is_drawn_and_only_the_rest_is_computing():
    query = "?y0=0.1&omega=20&k=10500"
    subs = state.split(state.assemble(state.parse_query(query)[0]))
    sweep = state.restore(subs["sweep"], "sweep")
    compute.steady_sweep(sweep.vehicle, 0.1, 0.1)  # the steady state is there, the window sweep not
    fig, status = freq_view(subs["sweep"], subs["point"], show_window=["on"], quick=True)
    assert fig.layout.meta["filling"] is True
    assert "The paper's window measurement: computing…" in _notes(fig) and NOTE not in _notes(fig)
    assert "steady state, period 1" in _names(fig) and not any("window" in n for n in _names(fig))
    assert "the paper's window measurement: computing…" in _text(status) and "steady onset" in _text(status)
    request = fill_request(fig, ["on"])
    assert request["window"] is True
    filled = freq_fill(request, subs["sweep"], subs["point"], False, ["on"])
    assert "paper's window measurement (peak, 2nd half of a run from rest)" in _names(filled["figure"])
    assert compute.cached_sweep(sweep.vehicle, 0.1, 0.1) is not None  # the fill computed it
    full, _ = freq_view(subs["sweep"], subs["point"], show_window=["on"], quick=True)
    assert fill_request(full, ["on"]) is no_update and to_json(full) == to_json(filled["figure"])


def test_the_pinned_baselines_ghost_is_in_the_quick_answer_when_cached():
    widgets = cb.to_widgets(state.parse_query("?y0=0.1&omega=20")[0])
    pinned = cb.sync_state(ids.PIN, "?y0=0.1&omega=20", widgets, None)["baseline"]
    b = baseline.baseline_of(pinned)
    got = _change("?y0=0.1&omega=20", ids.K, 10500.0, base=pinned)
    fig = got["drawn"]["freq"]
    assert fig.layout.meta["filling"] is True and "baseline's steady state" in _notes(fig)
    assert not [t for t in fig.data if t.legendgroup == "baseline"]  # its steady sweep is not cached yet
    compute.steady_sweep(b.vehicle, 0.1, 0.1)  # the baseline's, as its own view drew it
    got = _change("?y0=0.1&omega=20", ids.K, 10500.0, base=pinned)
    fig = got["drawn"]["freq"]
    assert fig.layout.meta["token"] == got["expected"] and got["expected"].endswith(f"|base-{b.token}")
    ghosts = [t for t in fig.data if t.legendgroup == "baseline"]
    lin = halfcar.linear_response(b.vehicle, compute.omega_grid(), 0.1, 0.1).amplitude / 0.1
    solid = [t for t in ghosts if t.line.dash == "solid"]
    assert len(solid) == 4 and len(ghosts) == 8 and NOTE in _notes(fig)
    np.testing.assert_allclose(np.asarray(solid[0].y, float), lin[:, 0], rtol=1e-6)
    filled = freq_fill(got["drawn"]["freq_fill"], got["subs"]["sweep"], got["subs"]["point"],
                       got["out"]["_mode"], False, pinned)
    full, _ = freq_view(got["subs"]["sweep"], got["subs"]["point"], got["out"]["_mode"], base=pinned)
    assert to_json(filled["figure"]) == to_json(full) and filled["tail"] == f"|n|base-{b.token}"


def test_presentation_mode_is_quick_too_and_its_fill_carries_its_theme():
    got = _change("?y0=0.1&omega=20&present=1", ids.K, 10500.0)
    fig, request = got["drawn"]["freq"], got["drawn"]["freq_fill"]
    assert got["expected"].endswith("|p") and fig.layout.meta["token"] == got["expected"]
    assert fig.layout.font.size == PRESENTATION.font and NOTE in _notes(fig)
    shown = [c for c in got["drawn"]["status_sweep"] if "dev" not in c.className.split()]  # the rest hidden
    assert " ms" not in _text(shown) and "steady state with lift-off: computing…" in _text(shown)
    filled = freq_fill(request, got["subs"]["sweep"], got["subs"]["point"], got["out"]["_mode"], False)
    assert filled["figure"].layout.font.size == PRESENTATION.font and filled["tail"] == "|p"


def test_a_road_with_a_lag_waits_for_S_too():
    got = _change("?y0=0.05&omega=20&lag=1", ids.K, 10500.0)
    fig, status = got["drawn"]["freq"], got["drawn"]["status_sweep"]
    sweep = state.restore(got["subs"]["sweep"], "sweep")
    assert sweep.phase == 1.0
    assert "Steady state with lift-off, the separation point S: computing…" in _notes(fig)
    assert not [s for s in fig.layout.shapes[len(FREQ_OMEGA_SHAPES):] if s.line.dash == "dot"]  # no S yet
    assert "no lift-off from rest" not in fig.layout.title.subtitle.text
    assert "the separation point S: computing…" in _text(status)
    lin = halfcar.linear_response(sweep.vehicle, compute.omega_grid(), 0.05, 0.05, 1.0).amplitude / 0.05
    np.testing.assert_allclose(np.asarray(fig.data[2].y, float), lin[:, 2], rtol=1e-6)
    filled = freq_fill(got["drawn"]["freq_fill"], got["subs"]["sweep"], got["subs"]["point"],
                       got["out"]["_mode"], False)
    S = halfcar.sweep(sweep.vehicle, 0.05, omega=compute.omega_grid(), phase=1.0).separation_omega
    text = _text(filled["status"])
    assert (f"ω = {S:.1f} rad/s" in text) if S is not None else ("no separation" in text)


def test_a_broken_continuation_in_the_fill_is_a_message_not_a_500(monkeypatch):
    got = _change("?y0=0.1&omega=20", ids.K, 10500.0)

    def broken(*_args, **_kwargs):
        raise RuntimeError("the period-1 continuation failed")

    monkeypatch.setattr(compute, "steady_sweep", broken)
    subs = got["subs"]
    filled = freq_fill(got["drawn"]["freq_fill"], subs["sweep"], subs["point"], got["out"]["_mode"], False)
    assert filled["token"] == got["expected"] == filled["figure"].layout.meta["token"]
    assert "Steady-state response not computed" in filled["figure"].layout.annotations[0].text
    assert "continuation failed" in _text(filled["status"])
    assert any(isinstance(c, html.Span) and "error" in c.className for c in filled["status"])


def test_an_invalid_input_is_a_message_with_nothing_to_fill():
    got = _change("?y0=0.1&omega=20", ids.K, -5.0)
    fig = got["drawn"]["freq"]
    assert "Invalid input" in fig.layout.annotations[0].text and got["drawn"]["freq_fill"] is no_update
    assert fill_request(fig, False) is no_update and fill_request(no_update, False) is no_update


# --- the fill as a background job, through Dash's own protocol -------------------------------------------


def _page():
    from app import server

    page = DashSession(flask_transport(server.test_client()))
    page.load()
    page.set(ids.VISIBLE, "data", ON_SCREEN)
    assert page.wait(timeout=120)
    return page


def test_the_fill_is_a_low_priority_job_that_a_newer_change_ends():
    import psutil

    page = _page()
    page.set(ids.Y0, "value", 0.0911)  # a new car: the quick answer now, a job for the steady state
    first = page.jobs["freq-filled.data"]
    proc = psutil.Process(job_pid(first))
    niceness = []
    while not niceness or niceness[-1] < JOB_NICE:  # it lowers itself first thing
        try:
            niceness.append(proc.nice())
        except psutil.NoSuchProcess:
            break
    assert niceness and niceness[-1] >= JOB_NICE, niceness
    page.set(ids.Y0, "value", 0.0822)  # before the first fill is done: the page names it as replaced
    second = page.jobs["freq-filled.data"]
    assert first.replaced and second is not first
    gone, _ = psutil.wait_procs([proc], timeout=20)  # the server killed it (and does not wait for it)
    assert gone or proc.status() == psutil.STATUS_ZOMBIE
    assert page.wait(timeout=120)
    filled = page.props[(ids.FREQ_FILLED, "data")]
    shown = page.props[(ids.FIG_FREQ, "figure")]
    assert filled["token"] == shown["layout"]["meta"]["token"]  # the fill is the second car's
    assert "0.0822" in str(page.props[(ids.STORE_SWEEP, "data")])
    assert all(r.status in (200, 204) for r in page.calls)


def test_the_fill_computes_only_in_a_free_job_slot():
    import psutil

    page = _page()
    with holding_slots(jobs_directory() / "slots", slot_count()):  # every slot taken
        page.set(ids.Y0, "value", 0.0733)
        job = page.jobs["freq-filled.data"]
        proc = psutil.Process(job_pid(job))
        time.sleep(1.5)
        page.poll()
        assert job.done is None and proc.is_running()  # it waits, asleep
        assert proc.cpu_times().user + proc.cpu_times().system < 1.0
    assert page.wait(timeout=120)  # a slot is free: it computes
    assert job.done is not None
    assert "0.0733" in str(page.props[(ids.STORE_SWEEP, "data")])


def test_an_undamped_car_gets_its_linear_response_and_window_and_the_reason_for_no_steady_state():
    query = "?y0=0.05&omega=20&c=0"
    subs = state.split(state.assemble(state.parse_query(query)[0]))
    quick, _ = freq_view(subs["sweep"], subs["point"], show_window=["on"], quick=True)
    filled = freq_fill(fill_request(quick, ["on"]), subs["sweep"], subs["point"], False, ["on"])
    fig, status = filled["figure"], filled["status"]
    assert LINEAR in _names(fig)  # the linear response stays (infinite on its poles, drawn elsewhere)
    assert "paper's window measurement (peak, 2nd half of a run from rest)" in _names(fig)
    assert not any(n and n.startswith("steady state") for n in _names(fig))  # no attractor claimed
    assert "No steady state without damping (c = 0)" in _notes(fig) and NOTE not in _notes(fig)
    assert "no motion settles" in _text(status)
    assert fill_request(fig, ["on"]) is no_update  # nothing more to come
