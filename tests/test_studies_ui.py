"""The "Design studies" panel: the background callback's body as a plain function, and in Chromium."""

from __future__ import annotations

import json
import math

import pytest

import halfcar
import halfcar.studies
from halfcar.cache import ResultCache
from halfcar.ui import compute, ids
from halfcar.ui.state import DEFAULTS, assemble
from halfcar.ui.studies import MAX_VALUES, parse_inputs, run_study

TIMEOUT = 60


@pytest.fixture(scope="module", autouse=True)
def fresh_cache(tmp_path_factory):
    compute.set_cache(ResultCache(tmp_path_factory.mktemp("studies-cache")))
    yield
    compute.set_cache(None)


def _store(**controls) -> dict:
    values = dict(DEFAULTS, **controls)
    values[ids.Y02] = values[ids.Y0]
    return json.loads(json.dumps(assemble(values)))  # as the browser sends it back


def _text(component) -> str:
    """All the text in a Dash component tree."""
    if isinstance(component, str | int | float):
        return str(component)
    if isinstance(component, list | tuple):
        return " ".join(_text(c) for c in component)
    children = getattr(component, "children", None)
    return "" if children is None else _text(children)


def _run(kind="kR", p=(0.3, 0.5, 3), kR="25000, 1000", y0="0.02, 0.1", threshold=7.0, store=None):
    calls: list[tuple] = []
    store = _store(y0=0.1) if store is None else store
    out = run_study(calls.append, kind, *p, kR, y0, threshold, store)
    return out, calls


def test_anti_roll_study_reports_progress_to_the_total_and_the_cache_serves_a_rerun():
    (fig, summary, message, style, done), calls = _run("kR", kR="25000, 1000")
    assert [c[:2] for c in calls][:3] == [(0, 2), (1, 2), (2, 2)]
    assert calls[-1][0] == calls[-1][1] == 2 and "done" in calls[-1][2]
    assert style == {}
    assert "0 from the cache" in _text(message)
    # the figure is the study's: two values, with and without separation
    assert len(fig.data) == 4 and "kR = 1000 N m/rad" in fig.data[2].name
    assert [t.name for t in summary.data] == ["with separation", "without separation (wheels on the road)"]
    # the same study again: every sweep from the cache, same numbers
    (fig2, _, message2, _, done2), _ = _run("kR", kR="25000, 1000")
    assert done2 == done and done["vehicle"] and done["inputs"][0] == "kR"  # what the result is for
    assert "2 from the cache" in _text(message2)
    assert list(fig2.data[0].y) == list(fig.data[0].y)


def test_mass_centre_study_matches_the_engine_and_lists_danger_zones():
    (fig, summary, message, _, _), calls = _run("p", p=(0.3, 0.5, 3), threshold=2.0)
    assert calls[-1][:2] == (3, 3)
    vehicle = halfcar.TABLE1.with_ratio(DEFAULTS[ids.P])
    direct = halfcar.studies.mass_centre_study(vehicle, (0.3, 0.4, 0.5), 0.1)
    assert list(summary.data[0].customdata) == pytest.approx(list(direct.peaks()), rel=1e-12)  # [rad]
    zones = direct.danger_zones(math.radians(2.0))
    assert len(zones[0]) > 0 and len(zones[2]) == 0  # p = 0.5: no roll on an equal road
    drawn = [s for s in fig.layout.shapes if (s.name or "").startswith("danger zone")]
    assert len(drawn) == sum(len(z) for z in zones)
    assert "danger zones: roll > 2°" in _text(message)


def test_amplitude_study_uses_its_own_amplitudes():
    (fig, summary, _, _, _), calls = _run("y0", y0="0.02; 0.1")
    assert calls[-1][:2] == (2, 2)
    assert "y0 = 0.02 m" in fig.data[0].name and "y0 = 0.1 m" in fig.data[2].name
    assert "separation points" in summary.layout.title.subtitle.text


def test_the_studys_own_road_amplitude_is_used_and_lifts_the_wheels():
    panel = run_study(lambda _p: None, "kR", 0.3, 0.5, 3, "25000", "", 7.0, _store(y0=0.01))  # panel: 0.01 m
    run = run_study(lambda _p: None, "kR", 0.3, 0.5, 3, "25000", "", 7.0, _store(y0=0.01), 0.1)
    assert "y0 = 0.1 m" in run[0].layout.title.text and "y0 = 0.01 m" in panel[0].layout.title.text
    s_panel = float(panel[2].children[1].children[1].children[0].children[1].children)
    s_study = float(run[2].children[1].children[1].children[0].children[1].children)
    assert s_study < 20.0 < 40.0 < s_panel  # at 0.1 m the wheels leave the road from ~13 rad/s on
    assert run[4]["inputs"][-1] == 0.1


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"kind": "kR", "kR": ""}, "enter at least one value"),
        ({"kind": "kR", "kR": "stiff"}, "'stiff' is not a number"),
        ({"kind": "kR", "kR": "-5"}, "`kR` must be >= 0"),
        ({"kind": "y0", "y0": "0, 0.1"}, "`y0` must be > 0"),
        ({"kind": "p", "p": (0.0, 0.5, 5)}, "`p from` must be > 0"),
        ({"kind": "p", "p": (0.3, 1.2, 5)}, "`p to` must be < 1"),
        ({"kind": "p", "p": (0.5, 0.3, 5)}, "`p to` must be larger"),
        ({"kind": "p", "p": (0.3, 0.5, "many")}, "must be a number"),
        ({"kind": "p", "p": (0.3, 0.5, 2.5)}, "whole number"),
        ({"kind": "p", "p": (0.3, 0.5, MAX_VALUES + 1)}, "number of p values"),
        ({"kind": "p", "p": (None, 0.5, 5)}, "must be a number"),
        ({"kind": "kR", "threshold": 0}, "`roll threshold` must be > 0"),
        ({"kind": "rocket"}, "`study` must be one of"),
    ],
)
def test_invalid_input_gives_a_message_not_a_traceback(kwargs, match):
    (_, _, message, style, _), calls = _run(**kwargs)
    assert style == {"display": "none"} and calls == []
    text = _text(message)
    assert "Invalid study input" in text and match in text, text


@pytest.mark.parametrize("store, match", [
    (None, "not ready"),
    ({"error": "`m` must be > 0 [kg], got -1.0"}, "`m` must be > 0"),
    ({"vehicle": "heavy"}, "Invalid input"),
])
def test_invalid_params_store_gives_a_message(store, match):
    calls: list = []
    _, _, message, style, _ = run_study(calls.append, "kR", 0.3, 0.5, 3, "1000", "", 7.0, store)
    assert style == {"display": "none"} and calls == [] and match in _text(message)


def test_parse_inputs_spaces_p_evenly():
    kind, values, threshold = parse_inputs("p", 0.30, 0.50, 21, "", "", 7)
    assert kind == "p" and len(values) == 21 and values[1] == pytest.approx(0.31)
    assert threshold == pytest.approx(math.radians(7))


# --- in the browser -------------------------------------------------------------------------


def _wait(dash_duo, predicate, timeout=TIMEOUT):
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(dash_duo.driver, timeout, poll_frequency=0.1).until(lambda _d: predicate())


def _open(dash_duo):
    pytest.importorskip("dash.testing")
    from app import app

    halfcar.sweep(halfcar.TABLE1, 0.1, omega=halfcar.frequency_grid(10.0, 20.0, 4))  # compile first
    dash_duo.start_server(app)
    # the params store is written (with the tokens the views will carry)
    _wait(dash_duo, lambda: dash_duo.driver.execute_script(
        f"var e = document.getElementById('{ids.VIEW_TOKENS}'); return !!(e && e.textContent);"))
    panel = dash_duo.find_element(f"#{ids.STUDY_PANEL}")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView()", panel)
    return panel


def _set_input(dash_duo, selector: str, text: str) -> None:
    from selenium.webdriver.common.keys import Keys

    el = dash_duo.find_element(selector)
    el.send_keys(Keys.CONTROL, "a")
    el.send_keys(Keys.DELETE)
    el.send_keys(text)
    _wait(dash_duo, lambda: el.get_attribute("value") == text)


def test_browser_anti_roll_study_runs_with_progress(dash_duo, tmp_path):
    _open(dash_duo)
    _set_input(dash_duo, f"#{ids.STUDY_KR_VALUES}", "25000, 2000")
    dash_duo.find_element(f"#{ids.STUDY_RUN}").click()
    # progress bar at the end, and the result figures drawn
    _wait(dash_duo, lambda: dash_duo.find_element(f"#{ids.STUDY_PROGRESS}").get_attribute("value") == "2")
    assert dash_duo.find_element(f"#{ids.STUDY_PROGRESS}").get_attribute("max") == "2"
    _wait(dash_duo, lambda: "2 of 2 sweeps" in dash_duo.find_element(f"#{ids.STUDY_PROGRESS_TEXT}").text)
    _wait(dash_duo, lambda: bool(dash_duo.find_elements(f"#{ids.STUDY_FIG} .gtitle")))
    title = dash_duo.find_element(f"#{ids.STUDY_FIG} .gtitle").text
    assert "Anti-roll stiffness kR" in title
    legend = dash_duo.find_element(f"#{ids.STUDY_FIG} .legend").text
    assert "kR = 2000 N m/rad" in legend
    assert len(dash_duo.find_elements(f"#{ids.STUDY_MESSAGE} tbody tr")) == 2
    _wait(dash_duo, lambda: dash_duo.find_element(f"#{ids.STUDY_RUN}").is_enabled())
    assert not dash_duo.find_element(f"#{ids.STUDY_CANCEL}").is_enabled()
    dash_duo.driver.set_window_size(1280, 800)
    panel = dash_duo.find_element(f"#{ids.STUDY_PANEL}")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView()", panel)
    dash_duo.driver.save_screenshot(str(tmp_path / "studies-panel.png"))
    # an invalid list: a message in the panel, no request error
    _set_input(dash_duo, f"#{ids.STUDY_KR_VALUES}", "soft")
    dash_duo.find_element(f"#{ids.STUDY_RUN}").click()
    _wait(dash_duo, lambda: "is not a number" in dash_duo.find_element(f"#{ids.STUDY_MESSAGE}").text)
    assert not dash_duo.find_element(f"#{ids.STUDY_RESULT}").is_displayed()
    assert dash_duo.get_logs() == []


def test_browser_cancel_stops_the_study(dash_duo):
    _open(dash_duo)
    dash_duo.find_element(f"#{ids.STUDY_KIND} input[value='p']").click()
    _set_input(dash_duo, f"#{ids.STUDY_P_COUNT}", str(MAX_VALUES))
    dash_duo.find_element(f"#{ids.STUDY_RUN}").click()
    _wait(dash_duo, lambda: dash_duo.find_element(f"#{ids.STUDY_CANCEL}").is_enabled())
    _wait(dash_duo, lambda: " of " in dash_duo.find_element(f"#{ids.STUDY_PROGRESS_TEXT}").text)
    dash_duo.find_element(f"#{ids.STUDY_CANCEL}").click()
    _wait(dash_duo, lambda: dash_duo.find_element(f"#{ids.STUDY_RUN}").is_enabled())
    assert not dash_duo.find_element(f"#{ids.STUDY_CANCEL}").is_enabled()
    import time

    time.sleep(2.0)  # a job that was not stopped would finish and show its result by now or soon after
    text = dash_duo.find_element(f"#{ids.STUDY_PROGRESS_TEXT}").text
    assert "done" not in text, text
    assert not dash_duo.find_element(f"#{ids.STUDY_RESULT}").is_displayed()
    assert not dash_duo.find_elements(f"#{ids.STUDY_FIG} .gtitle")
    assert dash_duo.get_logs() == []
