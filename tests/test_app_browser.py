"""End to end in headless Chromium (dash[testing]'s dash_duo): load, sliders, URL, presets, CSV."""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import WebDriverWait

import halfcar
from halfcar.cache import ResultCache
from halfcar.ui import compute, ids

pytest.importorskip("dash.testing")

from app import app

#: Generous: the machine is shared, and the first solver call may compile numba kernels.
TIMEOUT = 60


@pytest.fixture(scope="module", autouse=True)
def warm_engine(tmp_path_factory):
    """Compile the kernels before any browser waits on them; use a fresh on-disk cache."""
    compute.set_cache(ResultCache(tmp_path_factory.mktemp("browser-cache")))
    halfcar.simulate(halfcar.TABLE1, halfcar.Road.equal(0.1, 20.0), t_end=1.0, samples=11)
    halfcar.sweep(halfcar.TABLE1, 0.1, omega=halfcar.frequency_grid(10.0, 20.0, 4))
    yield
    compute.set_cache(None)


_STATE_JS = """
var figs = arguments[0], views = arguments[1];
var expected = document.getElementById('view-tokens');
expected = expected && expected.textContent ? JSON.parse(expected.textContent) : null;
var shown = figs.map(function (id) {
    var gd = document.querySelector('#' + id + ' .js-plotly-plot');
    return gd && gd.layout && gd.layout.meta ? gd.layout.meta.token : null;
});
// views off screen are drawn when they come into view (assets/visibility.js, same margin)
var onScreen = figs.map(function (id) {
    var el = document.getElementById(id);
    if (!el || el.offsetParent === null) { return false; }
    var r = el.getBoundingClientRect();
    return r.bottom > -150 && r.top < window.innerHeight + 150;
});
var ok = !!expected && views.every(function (v, i) { return !onScreen[i] || shown[i] === expected[v]; });
return {expected: expected ? JSON.stringify(expected) : null, ok: ok, onScreen: onScreen, shown: shown};
"""


def view_state(dash_duo) -> dict:
    return dash_duo.driver.execute_script(_STATE_JS, list(ids.FIGURES), list(ids.VIEWS))


def show(dash_duo, figure_id: str) -> str:
    """Scroll a view into sight and wait until it (and every view on screen) is up to date."""
    dash_duo.driver.execute_script(
        "document.getElementById(arguments[0]).scrollIntoView({block: 'center'});", figure_id
    )
    return wait_views(dash_duo)


def wait_views(dash_duo, other_than: str | None = None) -> str:
    """Wait until every view on screen shows the current parameters (and they are not ``other_than``).

    The page publishes the token each view will carry once up to date; a view
    whose inputs did not change keeps its figure and its token.
    """

    def drawn(_driver):
        st = view_state(dash_duo)
        return st["expected"] if st["ok"] and st["expected"] != other_than else False

    return WebDriverWait(dash_duo.driver, TIMEOUT, poll_frequency=0.1).until(drawn)


def status_text(dash_duo) -> str:
    return dash_duo.find_element(f"#{ids.STATUS}").text


def wait_status(dash_duo, pattern: str) -> re.Match:
    def found(_driver):
        return re.search(pattern, status_text(dash_duo)) or False

    return WebDriverWait(dash_duo.driver, TIMEOUT, poll_frequency=0.1).until(found)


def lift_offs(dash_duo) -> tuple[int, int]:
    m = wait_status(dash_duo, r"lift-offs: left (\d+), right (\d+)")
    return int(m.group(1)), int(m.group(2))


def slider_value(dash_duo, control: str) -> float:
    return float(dash_duo.find_element(f"#{control} [role=slider]").get_attribute("aria-valuenow"))


def save_full_page(dash_duo, path: Path) -> None:
    driver = dash_duo.driver
    driver.save_screenshot(str(path.with_name(path.stem + "-viewport.png")))
    height = driver.execute_script("return document.documentElement.scrollHeight")
    driver.set_window_size(1280, height + 140)
    time.sleep(1.0)
    driver.save_screenshot(str(path))
    driver.set_window_size(1280, 800)


def open_page(dash_duo, query: str = "") -> str:
    dash_duo.wait_for_page(url=dash_duo.server_url + "/" + query, timeout=TIMEOUT)
    return wait_views(dash_duo)


def test_page_loads_with_every_view_drawn_and_no_console_errors(dash_duo, tmp_path):
    dash_duo.start_server(app)
    token = wait_views(dash_duo)
    assert token
    for graph in ids.FIGURES:  # each view is drawn once it comes into view
        show(dash_duo, graph)
        title = dash_duo.find_element(f"#{graph} .gtitle").text
        assert title, f"{graph} has no title"
        assert dash_duo.find_elements(f"#{graph} .main-svg")
    assert len(dash_duo.find_elements("#fig-phase .gl-container canvas")) >= 1  # 3-D helices drawn
    wait_status(dash_duo, r"Sweep \(400 frequencies\)")
    assert len(dash_duo.find_elements(".bands-table tbody tr")) == len(halfcar.WAVELENGTHS)
    # the current value of each slider is shown next to its label
    assert dash_duo.find_element("#m-value").text == "420 kg"
    assert dash_duo.find_element("#y0-value").text == "0.010 m"
    save_full_page(dash_duo, tmp_path / "dashboard.png")
    assert dash_duo.get_logs() == []


def test_y0_slider_moved_with_the_keyboard_updates_the_figures(dash_duo):
    dash_duo.start_server(app)
    before = wait_views(dash_duo)
    thumb = dash_duo.find_element(f"#{ids.Y0} [role=slider]")
    for _ in range(4):
        thumb.send_keys(Keys.ARROW_RIGHT)
    after = wait_views(dash_duo, other_than=before)
    assert after != before
    assert slider_value(dash_duo, ids.Y0) == pytest.approx(0.014)
    assert dash_duo.find_element("#y0-value").text == "0.014 m"
    assert "y01 = 0.014 m" in dash_duo.find_element(f"#{ids.FIG_TIME} .gtitle").text
    assert "y0=0.014" in dash_duo.driver.current_url
    assert slider_value(dash_duo, ids.Y02) == pytest.approx(0.014)  # follows y0
    assert dash_duo.get_logs() == []


def test_url_restores_the_state_and_the_status_reports_lift_off(dash_duo):
    dash_duo.start_server(app)
    # Fig. 4: y0 = 0.1 m is far above the static tyre compression (~0.013 m): both wheels fly.
    open_page(dash_duo, "?y0=0.1&omega=20")
    left, right = lift_offs(dash_duo)
    assert left > 0 and right > 0
    assert slider_value(dash_duo, ids.Y0) == 0.1 and slider_value(dash_duo, ids.OMEGA) == 20
    # Fig. 2: y0 = 0.01 m at 8 rad/s: the wheels stay on the road.
    open_page(dash_duo, "?y0=0.01&omega=8")
    assert lift_offs(dash_duo) == (0, 0)
    # bad values are reported and replaced by defaults; the page still works
    open_page(dash_duo, "?m=heavy&y0=0.1&omega=20&p=7")
    wait_status(dash_duo, r"URL: .*m=heavy")
    assert "p=7" in status_text(dash_duo)
    assert slider_value(dash_duo, ids.M) == halfcar.TABLE1.m
    assert lift_offs(dash_duo)[0] > 0
    assert "m=heavy" not in dash_duo.driver.current_url
    assert dash_duo.get_logs() == []


def _preset(dash_duo, label: str):
    return dash_duo.driver.find_element(By.XPATH, f'//button[normalize-space()="{label}"]')


def test_presets_reproduce_their_figures_inputs(dash_duo):
    dash_duo.start_server(app)
    token = wait_views(dash_duo)
    _preset(dash_duo, "Fig. 4").click()
    token = wait_views(dash_duo, other_than=token)
    assert slider_value(dash_duo, ids.Y0) == 0.1 and slider_value(dash_duo, ids.OMEGA) == 20
    left, right = lift_offs(dash_duo)
    assert left > 0 and right > 0
    assert "y0=0.1" in dash_duo.driver.current_url and "omega=20" in dash_duo.driver.current_url
    _preset(dash_duo, "Fig. 3").click()
    token = wait_views(dash_duo, other_than=token)
    assert slider_value(dash_duo, ids.Y0) == 0.01 and slider_value(dash_duo, ids.Y02) == 0.02
    assert dash_duo.find_element(f"#{ids.UNEQUAL} input").is_selected()
    assert "y02 = 0.02 m" in dash_duo.find_element(f"#{ids.FIG_TIME} .gtitle").text
    assert lift_offs(dash_duo) == (0, 0)  # Fig. 3: both tyres still touch the ground
    _preset(dash_duo, "Fig. 13").click()
    wait_views(dash_duo, other_than=token)
    assert slider_value(dash_duo, ids.KR) == 1000
    _preset(dash_duo, "Reset").click()
    WebDriverWait(dash_duo.driver, TIMEOUT).until(lambda _d: slider_value(dash_duo, ids.KR) == 25000)
    assert dash_duo.get_logs() == []


def _downloaded(folder: Path, prefix: str) -> Path:
    def ready(_driver):
        done = [p for p in folder.glob(f"{prefix}*.csv") if p.stat().st_size > 0]
        return done[0] if done else False

    return ready


def test_csv_downloads_have_the_expected_columns(dash_duo):
    dash_duo.start_server(app)
    folder = Path(dash_duo.download_path)
    dash_duo.driver.execute_cdp_cmd(
        "Page.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(folder)}
    )
    open_page(dash_duo, "?y0=0.1&omega=20")
    dash_duo.find_element(f"#{ids.DOWNLOAD_TIME_BTN}").click()
    path = WebDriverWait(dash_duo.driver, TIMEOUT).until(_downloaded(folder, "halfcar_time"))
    lines = path.read_text().splitlines()
    assert lines[0].split(",") == [
        "t",
        "x",
        "phi",
        "x1",
        "x2",
        "x_dot",
        "phi_dot",
        "x1_dot",
        "x2_dot",
        "xr1",
        "xr2",
        "I1",
        "I2",
    ]
    assert len(lines) == 1 + 2001  # full resolution: 5 s at 400 samples per second
    window = [
        "omega",
        "x_linear",
        "phi_linear",
        "x1_linear",
        "x2_linear",
        "x_separation",
        "phi_separation",
        "x1_separation",
        "x2_separation",
        "airborne1",
        "airborne2",
    ]
    dash_duo.find_element(f"#{ids.DOWNLOAD_WINDOW_BTN}").click()
    path = WebDriverWait(dash_duo.driver, TIMEOUT).until(_downloaded(folder, "halfcar_window_sweep"))
    lines = path.read_text().splitlines()
    assert lines[0].split(",") == window and len(lines) == 1 + 400
    dash_duo.find_element(f"#{ids.DOWNLOAD_SWEEP_BTN}").click()  # the steady state: two more columns
    path = WebDriverWait(dash_duo.driver, TIMEOUT).until(_downloaded(folder, "halfcar_steady_sweep"))
    lines = path.read_text().splitlines()
    assert lines[0].split(",") == [*window, "period", "stable"] and len(lines) == 1 + 400
    assert dash_duo.get_logs() == []


def test_invalid_input_is_reported_not_crashed(dash_duo):
    dash_duo.start_server(app)
    token = wait_views(dash_duo)
    dash_duo.find_element(f"#{ids.MORE_DETAILS} summary").click()
    box = dash_duo.find_element(f"#{ids.IX}")
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys("-5", Keys.ENTER)
    wait_status(dash_duo, r"Invalid input: `Ix` must be >= 0\.001")
    show(dash_duo, ids.FIG_FREQ)
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: "Invalid input" in dash_duo.find_element(f"#{ids.FIG_FREQ} .annotation-text").text
    )
    invalid = view_state(dash_duo)["expected"]
    assert invalid != token
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys("820", Keys.ENTER)
    # the state answer carries the views too, so wait for it (not for the invalid state still on screen)
    assert wait_views(dash_duo, other_than=invalid) == token  # back to Table 1
    assert dash_duo.get_logs() == []


def _legend(dash_duo, graph: str) -> str:
    return dash_duo.find_element(f"#{graph} .legend").text


def test_frequency_view_shows_the_steady_state_and_overlays_the_window_on_request(dash_duo):
    dash_duo.start_server(app)
    open_page(dash_duo, "?y0=0.1&omega=41.5")
    show(dash_duo, ids.FIG_FREQ)
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: "Steady-state frequency response" in dash_duo.find_element(f"#{ids.FIG_FREQ} .gtitle").text
    )
    legend = _legend(dash_duo, ids.FIG_FREQ)
    for entry in ("linear (wheels on the road)", "steady state, period 1", "period 2",
                  "period-1 orbit, unstable", "chaotic: peaks in the road periods", "period doubling",
                  "fold"):
        assert entry in legend, entry
    assert "window measurement" not in legend
    wait_status(dash_duo, r"steady onset: ω = 16\.\d rad/s")
    caption = dash_duo.find_element(".card .caption").text
    assert caption.startswith("What you see")
    # the dashed unstable branch is drawn dashed in the browser too
    dashes = dash_duo.driver.execute_script(
        "var gd = document.querySelector('#fig-freq .js-plotly-plot');"
        "return gd.data.filter(function (t) { return t.name === 'period-1 orbit, unstable'; })"
        ".map(function (t) { return t.line.dash; });")
    assert dashes == ["dash"] * 4
    box = dash_duo.find_element(f"#{ids.WINDOW} input")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", box)
    box.click()
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: "paper's window measurement" in _legend(dash_duo, ids.FIG_FREQ))
    assert "window=1" in dash_duo.driver.current_url
    assert dash_duo.get_logs() == []


def test_steady_start_runs_on_the_orbit_and_the_url_carries_it(dash_duo):
    dash_duo.start_server(app)
    token = open_page(dash_duo, "?y0=0.1&omega=41.5")
    wait_status(dash_duo, r"start: from rest")
    dash_duo.find_element(f"#{ids.START} input[value='steady']").click()
    wait_views(dash_duo, other_than=token)
    wait_status(dash_duo, r"start: on the stable period-2 orbit")
    assert "start=steady" in dash_duo.driver.current_url
    assert "on the period-2 orbit" in dash_duo.find_element(f"#{ids.FIG_TIME} .gtitle").text
    assert dash_duo.get_logs() == []


def test_a_steady_state_preset_brings_its_view_into_sight(dash_duo):
    dash_duo.start_server(app)
    open_page(dash_duo)
    _preset(dash_duo, "Fold ω≈25.76").click()
    def in_sight(_d):
        top = dash_duo.driver.execute_script(
            "return document.getElementById(arguments[0]).getBoundingClientRect().top;", ids.FIG_FREQ)
        return 0 <= top < 400
    WebDriverWait(dash_duo.driver, TIMEOUT).until(in_sight)
    wait_views(dash_duo)
    assert slider_value(dash_duo, ids.OMEGA) == pytest.approx(25.76)
    assert dash_duo.find_element("#omega-value").text == "25.76 rad/s"
    assert dash_duo.find_element(f"#{ids.START} input[value='steady']").is_selected()
    assert dash_duo.get_logs() == []
