"""The bifurcation-diagram view: its figure, its view function and background job, and in Chromium.

The job's grid is a module setting of :mod:`halfcar.ui.compute` (``BIF_POINTS``,
``BIF_SETTLE``, ``BIF_SAMPLES``): the tests use a small one, so the diagram
takes well under a second; the cancel test a long one.
"""

from __future__ import annotations

import io
import itertools
import time

import numpy as np
import pytest
from dash import no_update

import halfcar
from halfcar import figures
from halfcar.analysis import BifurcationDiagram
from halfcar.cache import ResultCache
from halfcar.ui import compute, ids, state, views
from halfcar.ui.views.base import omega_of_click
from halfcar.ui.views.bifurcation import PENDING, STOPPED, bif_csv, bif_view, run_bifurcation
from halfcar.ui.views.jobs import Reports, job_settings

TIMEOUT = 60
#: A small grid around the first period doubling (41.425 rad/s at y0 = 0.1 m) and into the chaotic band.
SMALL = {"BIF_OMEGA_MIN": 38.0, "BIF_OMEGA_MAX": 70.0, "BIF_POINTS": 24, "BIF_SETTLE": 60, "BIF_SAMPLES": 16}


@pytest.fixture(scope="module", autouse=True)
def small_grid(tmp_path_factory):
    """A private cache and the small grid for every test here (restored afterwards)."""
    saved = {k: getattr(compute, k) for k in SMALL}
    for k, v in SMALL.items():
        setattr(compute, k, v)
    compute.set_cache(ResultCache(tmp_path_factory.mktemp("bif-cache")))
    yield
    compute.set_cache(None)
    for k, v in saved.items():
        setattr(compute, k, v)


def _subs(query: str) -> dict:
    values, warnings = state.parse_query(query)
    assert warnings == []
    return state.split(state.assemble(values))


def _synthetic() -> BifurcationDiagram:
    """Three frequencies: period 1, period 2, chaos; up and down sweeps that differ at the first."""
    omega = np.array([10.0, 20.0, 30.0])
    m = 8
    samples = np.zeros((2, 3, m, 8))
    samples[0, 0, :, 0] = 0.01  # up: period 1
    samples[1, 0, :, 0] = 0.03  # down: another period-1 orbit (hysteresis)
    samples[:, 1, :, 0] = np.tile([0.02, -0.02], m // 2)  # period 2
    samples[:, 2, :, 0] = np.linspace(-0.05, 0.05, m)  # chaos: all different
    return BifurcationDiagram(
        vehicle=halfcar.TABLE1, y01=0.1, y02=0.1, omega=omega, directions=("up", "down"), settle=50,
        n_samples=m, samples=samples, period_peaks=np.abs(samples[..., :4]),
        period=np.array([[1, 2, 0], [1, 2, 0]]), lyapunov=np.array([[-0.5, -0.2, 0.8], [-0.5, -0.2, 0.7]]),
        chaotic=np.array([[False, False, True], [False, False, True]]), compute_seconds=1.25,
    )


# --- the figure ------------------------------------------------------------------------------------------


def test_figure_draws_n_points_for_period_n_and_the_cloud_where_chaotic():
    fig = figures.bifurcation_figure(_synthetic(), 0, omega_now=20.0)
    assert fig.layout.xaxis.title.text == "road frequency ω [rad/s]"
    assert fig.layout.yaxis.title.text == "body bounce x(kT) [m]"
    up = [tr for tr in fig.data if tr.legendgroup == "up"]
    down = [tr for tr in fig.data if tr.legendgroup == "down"]
    assert up and down and up[0].marker.color != down[0].marker.color  # two colours
    assert [tr.showlegend for tr in up].count(True) == 1 and [tr.showlegend for tr in down].count(True) == 1
    assert fig.data[-1].legendgroup == "up"  # the upward dots are drawn over the downward circles
    periodic = next(tr for tr in up if "period %{customdata" in tr.hovertemplate)
    x, y = np.asarray(periodic.x), np.asarray(periodic.y)
    assert (x == 10.0).sum() == 1 and (x == 20.0).sum() == 2  # one point for period 1, two for period 2
    assert sorted(y[x == 20.0]) == pytest.approx([-0.02, 0.02])
    assert list(np.asarray(periodic.customdata)[x == 20.0, 0]) == [2, 2]
    chaos = next(tr for tr in up if "chaotic" in tr.hovertemplate)
    assert len(chaos.x) == 8 and set(chaos.x) == {30.0}  # all M samples: the cloud
    assert np.asarray(chaos.customdata)[0, 0] == pytest.approx(0.8)
    assert "Lyapunov exponent" in chaos.hovertemplate
    down_periodic = next(tr for tr in down if "period %{customdata" in tr.hovertemplate)
    assert float(np.asarray(down_periodic.y)[np.asarray(down_periodic.x) == 10.0][0]) == pytest.approx(0.03)
    now = fig.layout.shapes[figures.BIF_OMEGA_SHAPES[0]]
    assert now.x0 == now.x1 == 20.0 and now.visible
    assert "click a point" in fig.layout.title.subtitle.text
    with pytest.raises(ValueError, match="coordinate"):
        figures.bifurcation_figure(_synthetic(), 5)


def test_figure_shows_the_chosen_coordinate_with_its_unit():
    d = _synthetic()
    fig = figures.bifurcation_figure(d, 1)
    assert fig.layout.yaxis.title.text == "roll φ(kT) [°]"  # degrees on the axis, radians in the hover
    assert "φ(kT)" in fig.data[0].hovertemplate and "rad" in fig.data[0].hovertemplate
    cd = np.asarray(fig.data[0].customdata)
    assert np.allclose(np.asarray(fig.data[0].y), np.degrees(cd[:, 1]), rtol=1e-5)


def test_placeholder_keeps_the_axes_and_the_current_omega_line():
    fig = figures.bifurcation_placeholder_figure("press Compute", 33.0, 2, (1.0, 100.0))
    assert fig.layout.shapes[figures.BIF_OMEGA_SHAPES[0]].x0 == 33.0
    assert "press Compute" in fig.layout.annotations[0].text
    assert fig.layout.xaxis.title.text == "road frequency ω [rad/s]"
    assert "[m]" in fig.layout.yaxis.title.text and not fig.data


# --- the view function and the job ----------------------------------------------------------------------


def test_view_requests_the_job_when_not_cached_and_draws_the_diagram_when_it_is():
    subs = _subs("?y0=0.1&omega=41.5")
    expected = views.view_tokens(subs)["bifurcation"]
    fig, request = bif_view(subs["sweep"], subs["point"], "x")
    assert fig.layout.meta["token"] == expected  # the page counts the view as drawn
    assert request["token"] == subs["sweep"]["token"]
    assert "Computing" in fig.layout.annotations[0].text
    # not known to be on screen: no request, and a token the page will see as out of date
    fig, request = bif_view(subs["sweep"], subs["point"], "x", request=False)
    assert request is no_update and fig.layout.meta["token"] == expected + PENDING
    calls: list = []
    out = run_bifurcation(calls.append, ids.BIF_REQUEST, 0, {"token": subs["sweep"]["token"]}, subs["sweep"],
                          subs["point"], "phi")
    assert out.layout.meta["token"] == expected
    assert out.layout.yaxis.title.text == "roll φ(kT) [°]"
    total = 2 * SMALL["BIF_POINTS"]
    assert calls[0][:2] == (0, total) and calls[-1][:2] == (total, total) and "done" in calls[-1][2]
    assert all(a[0] <= b[0] for a, b in itertools.pairwise(calls))
    # now from the cache: the figure at once, no request; the current-omega line where it should be
    fig, request = bif_view(subs["sweep"], subs["point"], "x1")
    assert request is no_update and fig.data and fig.layout.yaxis.title.text == "left wheel x1(kT) [m]"
    assert fig.layout.shapes[0].x0 == 41.5
    diagram = compute.cached_bifurcation(halfcar.VehicleParams(**subs["sweep"]["vehicle"]), 0.1, 0.1).result
    assert diagram.omega.size == SMALL["BIF_POINTS"] and diagram.settle == SMALL["BIF_SETTLE"]
    # past the period doubling the diagram has period 2; in the band above 64 rad/s no period
    assert 2 in diagram.period[0] and 1 in diagram.period[0]
    # a point move alone: a patch of the current-omega line
    moved = _subs("?y0=0.1&omega=45")["point"]
    patch, _ = bif_view(subs["sweep"], moved, "x", point_only=True)
    ops = {tuple(op["location"]): op["params"]["value"] for op in patch.to_plotly_json()["operations"]}
    assert ops[("layout", "shapes", 0, "x0")] == 45.0


def test_cache_key_has_every_input():
    subs = _subs("?y0=0.1&omega=41.5")
    vehicle = halfcar.VehicleParams(**subs["sweep"]["vehicle"])
    compute.bifurcation(vehicle, 0.1, 0.1)
    assert compute.cached_bifurcation(vehicle, 0.1, 0.1) is not None
    assert compute.cached_bifurcation(vehicle, 0.1, 0.09) is None
    assert compute.cached_bifurcation(vehicle.with_ratio(0.45), 0.1, 0.1) is None
    for key, value in (("BIF_SETTLE", 61), ("BIF_SAMPLES", 17), ("BIF_POINTS", 25), ("BIF_OMEGA_MAX", 71.0)):
        saved = getattr(compute, key)
        setattr(compute, key, value)
        try:
            assert compute.cached_bifurcation(vehicle, 0.1, 0.1) is None, key
        finally:
            setattr(compute, key, saved)


def test_a_cancelled_diagram_is_not_cached():
    vehicle = halfcar.TABLE1.with_ratio(0.41)
    with pytest.raises(compute.Cancelled):
        compute.bifurcation(vehicle, 0.1, 0.1, progress=lambda done, total: done < 3)
    assert compute.cached_bifurcation(vehicle, 0.1, 0.1) is None


@pytest.mark.parametrize(("trigger", "clicks", "asked"), [
    (ids.BIF_RUN, 0, None), (ids.BIF_RUN, True, None), (ids.BIF_RUN, "5", None),
    (ids.BIF_REQUEST, 1, {"token": "forged"}), (ids.BIF_REQUEST, 1, "x"), (None, 3, None),
])
def test_the_job_runs_only_when_really_asked(trigger, clicks, asked):
    subs = _subs("?y0=0.1&omega=41.5")
    calls: list = []
    assert run_bifurcation(calls.append, trigger, clicks, asked, subs["sweep"], subs["point"]) is no_update
    assert calls == []


def test_the_job_answers_with_its_last_report_and_a_stopped_job_says_cancelled():
    """The page applies the progress default when a job ends, then the job's answer: "done" must be in it."""
    subs = _subs("?y0=0.1&omega=41.5&m=415")
    sent: list = []
    reports = Reports(sent.append)
    assert reports.last() == (0, 1, "")  # a job not asked for clears the bar
    asked = {"token": subs["sweep"]["token"]}
    run_bifurcation(reports, ids.BIF_REQUEST, 0, asked, subs["sweep"], subs["point"])
    total = 2 * SMALL["BIF_POINTS"]
    assert reports.last() == sent[-1] and reports.last()[:2] == (total, total) and "done" in reports.last()[2]
    settings = job_settings(ids.BIF_RUN, ids.BIF_CANCEL, ids.BIF_PROGRESS, ids.BIF_PROGRESS_TEXT, STOPPED)
    assert len(settings["progress_default"]) == len(settings["progress"]) == len(reports.last())
    assert "cancelled" in settings["progress_default"][-1]


def test_the_job_refuses_an_invalid_store_with_a_message():
    calls: list = []
    fig = run_bifurcation(calls.append, ids.BIF_RUN, 1, None, {"vehicle": "heavy"}, None)
    assert "Invalid input" in fig.layout.annotations[0].text and calls == []


def test_csv_has_the_cli_columns():
    values, _ = state.parse_query("?y0=0.1&omega=41.5")
    download = bif_csv(state.assemble(values))
    lines = download["content"].splitlines()
    comments = [line for line in lines if line.startswith("#")]  # the parameter header block comes first
    assert lines[: len(comments)] == comments and comments[0] == f"# halfcar {halfcar.__version__}"
    assert "# k = 10000.0 [N/m]" in comments
    header = lines[len(comments)].split(",")
    assert header == ["omega", "direction", "sample", "x", "phi", "x1", "x2"]
    rows = lines[len(comments) + 1:]
    assert len(rows) == 2 * SMALL["BIF_POINTS"] * SMALL["BIF_SAMPLES"]
    assert {r.split(",")[1] for r in rows} == {"up", "down"}
    data = np.loadtxt(io.StringIO("\n".join(r.replace(",up,", ",0,").replace(",down,", ",1,") for r in rows)),
                      delimiter=",")
    assert data[:, 0].min() == pytest.approx(SMALL["BIF_OMEGA_MIN"])
    assert bif_csv({"error": "bad"}) is None


@pytest.mark.parametrize(("click", "omega"), [
    ({"points": [{"x": 41.4436, "y": 0.1}]}, 41.44),
    ({"points": [{"x": 100.0}]}, 100.0),
    ({"points": [{"x": 250.0}]}, None),
    ({"points": [{"x": "41"}]}, None),
    ({"points": [{"x": float("nan")}]}, None),
    ({"points": []}, None),
    (None, None),
    ("garbage", None),
    ({"points": [True]}, None),
])
def test_a_click_sets_omega_inside_the_slider_range_only(click, omega):
    assert omega_of_click(click) == omega


def test_state_answer_asks_for_the_job_only_with_the_view_on_screen():
    from halfcar.ui import callbacks

    first = callbacks.sync_state(None, "?y0=0.1&omega=41.5&p=0.47", {}, None)
    widgets = dict(first["controls"])
    widgets[ids.KR] = 20000.0
    out = callbacks.sync_state(ids.KR, "", widgets, first["store"])
    off = callbacks.state_views(out["_values"], out["_subs"], out["_old"], {"visible": ["time"], "stale": []})
    assert off["bifurcation"] is no_update and off["bif_request"] is no_update
    on = {"visible": ["bifurcation"], "stale": []}
    drawn = callbacks.state_views(out["_values"], out["_subs"], out["_old"], on)
    assert drawn["bif_request"]["token"] == out["_subs"]["sweep"]["token"]
    assert drawn["bifurcation"].layout.meta["token"] == views.view_tokens(out["_subs"])["bifurcation"]


# --- in the browser ------------------------------------------------------------------------------------


def _wait(dash_duo, predicate, timeout=TIMEOUT):
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(dash_duo.driver, timeout, poll_frequency=0.05).until(lambda _d: predicate())


def _js(dash_duo, code, *args):
    return dash_duo.driver.execute_script(code, *args)


_GD = "var gd = document.querySelector('#fig-bifurcation .js-plotly-plot');"


def _open_bif(dash_duo, query):
    pytest.importorskip("dash.testing")
    from app import app

    halfcar.sweep(halfcar.TABLE1, 0.1, omega=halfcar.frequency_grid(10.0, 20.0, 4))  # compile first
    dash_duo.start_server(app)
    dash_duo.wait_for_page(url=dash_duo.server_url + "/" + query, timeout=TIMEOUT)
    _wait(dash_duo, lambda: _js(dash_duo, "var e = document.getElementById('view-tokens'); "
                                          "return !!(e && e.textContent);"))


def _traces(dash_duo) -> int:
    return _js(dash_duo, _GD + "return gd && gd.data ? gd.data.length : -1;")


def _text(dash_duo, component_id: str) -> str:
    return dash_duo.find_element(f"#{component_id}").text


def _scroll_to_bif(dash_duo):
    _js(dash_duo, "document.getElementById('fig-bifurcation').closest('.card')"
                  ".scrollIntoView({block: 'start'});")


def test_browser_diagram_runs_with_progress_and_a_click_sets_omega(dash_duo):
    _open_bif(dash_duo, "?y0=0.1&omega=30&m=430")
    _wait(dash_duo, lambda: "fig-bifurcation" in _js(dash_duo, "return document.body.innerHTML;"))
    start = time.perf_counter()
    _scroll_to_bif(dash_duo)  # on screen and not cached: the job starts by itself
    # The first report the page shows: "k of n" -- or already "done", when the small job (well under a
    # second once the server's kernels are loaded) ends before the first poll.  That intermediate
    # reports reach the page is the cancel test's (a long job).
    _wait(dash_duo, lambda: any(w in _text(dash_duo, ids.BIF_PROGRESS_TEXT) for w in (" of ", "done")))
    shown = time.perf_counter() - start
    _wait(dash_duo, lambda: "done" in _text(dash_duo, ids.BIF_PROGRESS_TEXT))
    _wait(dash_duo, lambda: _traces(dash_duo) > 0)
    assert shown < 5.0, shown  # (the request comes with the scroll; measured, not only "eventually")
    total = str(2 * SMALL["BIF_POINTS"])
    assert dash_duo.find_element(f"#{ids.BIF_PROGRESS}").get_attribute("value") == total
    assert dash_duo.find_element(f"#{ids.BIF_RUN}").is_enabled()
    assert not dash_duo.find_element(f"#{ids.BIF_CANCEL}").is_enabled()
    assert "Bifurcation diagram" in dash_duo.find_element("#fig-bifurcation .gtitle").text
    legend = dash_duo.find_element("#fig-bifurcation .legend").text
    assert "upward sweep" in legend and "downward sweep" in legend
    # a click on a sample sets omega: the slider, the URL, the time response follow
    _js(dash_duo, """
        var gd = document.querySelector('#fig-bifurcation .js-plotly-plot');
        gd.emit('plotly_click', {points: [{x: 44.44, y: 0.1, curveNumber: 0, pointNumber: 0}]});
    """)
    _wait(dash_duo, lambda: "omega=44.44" in dash_duo.driver.current_url)
    slider = dash_duo.find_element(f"#{ids.OMEGA} [role=slider]")
    assert float(slider.get_attribute("aria-valuenow")) == pytest.approx(44.44)
    _wait(dash_duo, lambda: dash_duo.find_element("#omega-value").text == "44.44 rad/s")
    _wait(dash_duo, lambda: _js(dash_duo, _GD + "return gd.layout.shapes[0].x0;") == pytest.approx(44.44))
    # another coordinate: drawn from the cache, no job
    dash_duo.find_element(f"#{ids.BIF_COORD} input[value='x2']").click()
    _wait(dash_duo, lambda: "x2(kT)" in _js(dash_duo, _GD + "return gd.layout.yaxis.title.text;"))
    assert "coord=x2" in dash_duo.driver.current_url
    assert dash_duo.get_logs() == []


def test_browser_diagram_can_be_cancelled(dash_duo, monkeypatch):
    monkeypatch.setattr(compute, "BIF_POINTS", 400)  # a long job: several seconds
    monkeypatch.setattr(compute, "BIF_OMEGA_MIN", 1.0)
    monkeypatch.setattr(compute, "BIF_OMEGA_MAX", 100.0)
    monkeypatch.setattr(compute, "BIF_SETTLE", 400)
    _open_bif(dash_duo, "?y0=0.1&omega=30&m=440")
    _scroll_to_bif(dash_duo)
    _wait(dash_duo, lambda: dash_duo.find_element(f"#{ids.BIF_CANCEL}").is_enabled())
    _wait(dash_duo, lambda: " of " in _text(dash_duo, ids.BIF_PROGRESS_TEXT))
    dash_duo.find_element(f"#{ids.BIF_CANCEL}").click()
    _wait(dash_duo, lambda: dash_duo.find_element(f"#{ids.BIF_RUN}").is_enabled())
    assert not dash_duo.find_element(f"#{ids.BIF_CANCEL}").is_enabled()
    _wait(dash_duo, lambda: "cancelled" in _text(dash_duo, ids.BIF_PROGRESS_TEXT))
    time.sleep(3.0)  # a job that was not stopped would report on or finish
    assert "cancelled" in _text(dash_duo, ids.BIF_PROGRESS_TEXT)
    assert _traces(dash_duo) == 0  # still the empty axes
    assert "Compute" in dash_duo.find_element(f"#{ids.BIF_RUN}").text
    assert dash_duo.get_logs() == []
