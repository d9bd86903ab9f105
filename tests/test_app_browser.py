"""End to end in headless Chromium (dash[testing]'s dash_duo): load, sliders, URL, presets, CSV."""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest
from selenium.common.exceptions import TimeoutException
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import WebDriverWait

import halfcar
from halfcar import figures
from halfcar.cache import ResultCache
from halfcar.ui import compute, ids

pytest.importorskip("dash.testing")

from app import app

#: Generous: the machine is shared, and the first solver call may compile numba kernels.
TIMEOUT = 60


@pytest.fixture(scope="module", autouse=True)
def fresh_cache(tmp_path_factory):
    """A fresh on-disk cache (the kernels are compiled by conftest before any browser test)."""
    compute.set_cache(ResultCache(tmp_path_factory.mktemp("browser-cache")))
    yield
    compute.set_cache(None)


_STATE_JS = """
var figs = arguments[0], views = arguments[1];
var expected = document.getElementById('view-tokens');
expected = expected && expected.textContent ? JSON.parse(expected.textContent) : null;
var shown = figs.map(function (id) {
    var el = document.getElementById(id);
    if (el && el.hasAttribute('data-token')) { return el.getAttribute('data-token'); }  // the moving car
    var gd = el && el.querySelector('.js-plotly-plot');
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
    """Scroll a view into sight and wait until it (and every view on screen) is up to date.

    Twice: a view is drawn as it comes into view, and a graph not drawn yet can be laid out
    otherwise than once drawn, so the second scroll puts the drawn view where it is asked for.
    """
    for _ in range(2):
        dash_duo.driver.execute_script(
            "document.getElementById(arguments[0]).scrollIntoView({block: 'center'});", figure_id
        )
        token = wait_views(dash_duo)
    return token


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
    shown = dict(zip(ids.FIGURES, view_state(dash_duo)["shown"], strict=True))
    assert shown[ids.FIG_TIME] and not shown[ids.FIG_FREQ]  # the first screen first; the rest when seen
    for graph in ids.FIGURES:  # each view is drawn once it comes into view
        show(dash_duo, graph)
        if graph == ids.CAR_ANIMATION:
            assert dash_duo.find_elements(f"#{graph} svg #car-body")  # the drawing, not a plotly graph
            continue
        if graph == ids.COMPARE_TABLE:  # a table; with nothing pinned, how to pin a design
            assert "No baseline pinned" in dash_duo.find_element(f"#{graph}").text
            continue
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
    assert "y0 = 0.014 m" in dash_duo.find_element(f"#{ids.FIG_TIME} .gtitle").text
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


def _table_lines(path: Path) -> list[str]:
    """The lines of a downloaded CSV under its ``#`` parameter header (which must name the version)."""
    lines = path.read_text().splitlines()
    assert lines[0] == f"# halfcar {halfcar.__version__}"
    return [line for line in lines if not line.startswith("#")]


def test_csv_downloads_have_the_expected_columns(dash_duo):
    dash_duo.start_server(app)
    folder = Path(dash_duo.download_path)
    dash_duo.driver.execute_cdp_cmd(
        "Page.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(folder)}
    )
    open_page(dash_duo, "?y0=0.1&omega=20")
    dash_duo.find_element(f"#{ids.DOWNLOAD_TIME_BTN}").click()
    path = WebDriverWait(dash_duo.driver, TIMEOUT).until(_downloaded(folder, "halfcar_time"))
    lines = _table_lines(path)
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
    lines = _table_lines(path)
    assert lines[0].split(",") == window and len(lines) == 1 + 400
    dash_duo.find_element(f"#{ids.DOWNLOAD_SWEEP_BTN}").click()  # the steady state: two more columns
    path = WebDriverWait(dash_duo.driver, TIMEOUT).until(_downloaded(folder, "halfcar_steady_sweep"))
    lines = _table_lines(path)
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


_FREQ_JS = """
var gd = document.querySelector('#fig-freq .js-plotly-plot');
var tokens = document.getElementById('view-tokens');
if (!gd || !gd.layout || !gd.layout.meta || !tokens || !tokens.textContent) { return null; }
return {token: gd.layout.meta.token, filling: !!gd.layout.meta.filling,
        expected: JSON.parse(tokens.textContent).freq};
"""


def wait_filled(dash_duo) -> str:
    """Wait until the frequency view shows the current parameters in full (its fill painted, if any)."""

    def filled(_driver):
        st = dash_duo.driver.execute_script(_FREQ_JS)
        return st["token"] if st and st["token"] == st["expected"] and not st["filling"] else False

    return WebDriverWait(dash_duo.driver, TIMEOUT, poll_frequency=0.1).until(filled)


def test_frequency_view_shows_the_steady_state_and_overlays_the_window_on_request(dash_duo):
    dash_duo.start_server(app)
    open_page(dash_duo, "?y0=0.1&omega=41.5")
    show(dash_duo, ids.FIG_FREQ)
    wait_filled(dash_duo)  # the steady state follows the quick answer
    assert "Steady-state frequency response" in dash_duo.find_element(f"#{ids.FIG_FREQ} .gtitle").text
    legend = _legend(dash_duo, ids.FIG_FREQ)
    for entry in ("linear (wheels on the road)", "steady state, period 1", "period 2",
                  "period-1 orbit, unstable", "chaotic: peaks in the road periods", "period doubling",
                  "fold"):
        assert entry in legend, entry
    assert "window measurement" not in legend
    wait_status(dash_duo, r"steady onset: ω = 16\.\d rad/s")
    caption = dash_duo.find_element(".card .caption").text
    assert caption.startswith("What you see")
    # the line language in the browser too: the unstable branch dotted, the steady state with lift-off dashed
    dashes = dash_duo.driver.execute_script(
        "var gd = document.querySelector('#fig-freq .js-plotly-plot');"
        "var of = function (n) { return gd.data.filter(function (t) { return t.name === n; })"
        ".map(function (t) { return t.line.dash; }); };"
        "return [of('period-1 orbit, unstable'), of('steady state, period 1'),"
        " of('linear (wheels on the road)')];")
    assert dashes == [["dot"] * 4, ["dash"] * 4, [None] * 4]
    box = dash_duo.find_element(f"#{ids.WINDOW} input")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", box)
    box.click()
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: "paper's window measurement" in _legend(dash_duo, ids.FIG_FREQ))
    assert "window=1" in dash_duo.driver.current_url
    assert dash_duo.get_logs() == []


#: Every state the frequency view goes through, sampled every 20 ms: its token, whether it is a quick
#: figure, whether it has the steady state's traces and the computing note, the current-omega line, the
#: status line's sweep part; and every fill that reached the page, painted or dropped (assets/freqfill.js).
_FREQ_LOG_JS = """
window.freqLog = [];
window.fillCalls = [];
var gate = window.dash_clientside.freq.fill;
window.dash_clientside.freq.fill = function (filled) {
  var out = gate.apply(this, arguments), nu = window.dash_clientside.no_update;
  window.fillCalls.push({token: filled && filled.token, painted: out[0] !== nu});
  return out;
};
window.freqLogTimer = setInterval(function () {
  var gd = document.querySelector('#fig-freq .js-plotly-plot');
  if (!gd || !gd.layout || !gd.layout.meta) { return; }
  var names = (gd.data || []).map(function (t) { return t.name; });
  var notes = (gd.layout.annotations || []).map(function (a) { return a.text || ''; }).join(' ');
  var s = {token: gd.layout.meta.token, filling: !!gd.layout.meta.filling,
           steady: names.indexOf('steady state, period 1') >= 0,
           linear: names.indexOf('linear (wheels on the road)') >= 0,
           note: notes.indexOf('Steady state with lift-off: computing') >= 0,
           omega: gd.layout.shapes && gd.layout.shapes[0] ? gd.layout.shapes[0].x0 : null,
           status: document.getElementById('status-sweep').textContent};
  var last = window.freqLog[window.freqLog.length - 1];
  if (!last || JSON.stringify(last) !== JSON.stringify(s)) { window.freqLog.push(s); }
}, 20);
"""


@pytest.fixture
def slow_steady_sweep(monkeypatch):
    """The steady sweep takes 1.5 s longer (the server runs in this process): the quick answer stays
    on screen long enough to be seen, and a second change lands before the fill."""
    original = compute.steady_sweep

    def slow(*args, **kwargs):
        time.sleep(1.5)
        return original(*args, **kwargs)

    monkeypatch.setattr(compute, "steady_sweep", slow)


def _set(dash_duo, control: str, value: float) -> None:
    """Set a control as a user would (dash's set_props: the state callback follows)."""
    dash_duo.driver.execute_script(
        "window.dash_clientside.set_props(arguments[0], {value: arguments[1]});", control, value)


def _freq_log(dash_duo) -> list[dict]:
    return dash_duo.driver.execute_script("return window.freqLog")


def _fills(dash_duo) -> list[dict]:
    return dash_duo.driver.execute_script("return window.fillCalls")


def test_a_new_car_draws_the_linear_response_at_once_and_the_steady_state_after(dash_duo, slow_steady_sweep):
    dash_duo.start_server(app)
    open_page(dash_duo, "?y0=0.1&omega=20")
    show(dash_duo, ids.FIG_FREQ)
    first = wait_filled(dash_duo)
    dash_duo.driver.execute_script(_FREQ_LOG_JS)
    _set(dash_duo, ids.K, 10500.0)  # a vehicle slider: a new car, its steady state not in the cache
    wait_status(dash_duo, r"steady state with lift-off: computing…")
    new = wait_filled(dash_duo)
    assert new != first
    log = [s for s in _freq_log(dash_duo) if s["token"] == new]
    quick, full = log[0], log[-1]
    assert quick["filling"] and quick["note"] and quick["linear"] and not quick["steady"]
    assert "computing" in quick["status"] and "steady onset" not in quick["status"]
    assert not full["filling"] and not full["note"] and full["steady"] and full["linear"]
    assert re.search(r"steady onset: ω = \d+\.\d rad/s", full["status"]) and "computing" not in full["status"]
    assert "separation point S" in quick["status"] and "separation point S" in full["status"]
    # omega moved while the steady state is computed: the quick figure's lines move (a patch), and
    # the fill, for the same car, is painted with them where omega is now
    _set(dash_duo, ids.K, 11000.0)
    wait_status(dash_duo, r"steady state with lift-off: computing…")
    _set(dash_duo, ids.OMEGA, 30.0)
    moved = wait_filled(dash_duo)
    shown = _freq_log(dash_duo)[-1]
    assert shown["token"] == moved and shown["steady"] and shown["omega"] == 30.0
    assert any(s["filling"] and s["omega"] == 30.0 for s in _freq_log(dash_duo))  # patched while quick
    last = _fills(dash_duo)[-1]
    assert last["painted"] and last["token"] != moved  # asked for at the old omega, painted at the new
    assert dash_duo.get_logs() == []


def test_a_fill_for_a_car_left_meanwhile_is_never_painted(dash_duo, slow_steady_sweep):
    dash_duo.start_server(app)
    open_page(dash_duo, "?y0=0.1&omega=20")
    show(dash_duo, ids.FIG_FREQ)
    first = wait_filled(dash_duo)
    dash_duo.driver.execute_script(_FREQ_LOG_JS)
    _set(dash_duo, ids.K, 12500.0)  # a new car: a quick answer, its fill under way (1.5 s and more)
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: any(s["filling"] and s["token"] != first for s in _freq_log(dash_duo)))
    _set(dash_duo, ids.K, 10000.0)  # back before the fill: that car is in the cache, drawn in full at once
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: (_freq_log(dash_duo)[-1]["token"] == first and not _freq_log(dash_duo)[-1]["filling"]))
    left = {s["token"] for s in _freq_log(dash_duo) if s["filling"]}
    # the old car's fill comes back: the page drops it
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: any(f["token"] in left for f in _fills(dash_duo)))
    assert not any(f["painted"] for f in _fills(dash_duo) if f["token"] in left)
    time.sleep(0.3)
    log = _freq_log(dash_duo)
    assert not any(s["token"] in left and not s["filling"] for s in log), log  # never on screen
    assert log[-1]["token"] == first and log[-1]["steady"] and wait_filled(dash_duo) == first
    assert dash_duo.get_logs() == []


def test_steady_start_runs_on_the_orbit_and_the_url_carries_it(dash_duo):
    dash_duo.start_server(app)
    token = open_page(dash_duo, "?y0=0.1&omega=41.5")
    wait_status(dash_duo, r"start: from rest")
    dash_duo.find_element(f"#{ids.START} input[value='steady']").click()
    wait_views(dash_duo, other_than=token)
    wait_status(dash_duo, r"start: on the stable period-2 orbit")
    assert "start=steady" in dash_duo.driver.current_url
    assert "on the period-2 orbit" in dash_duo.driver.execute_script(
        "return document.querySelector('#fig-time .js-plotly-plot').layout.title.subtitle.text")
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


# --- a dashboard a lecturer can run live (issue 9) --------------------------------------------------------

SIZES = ((390, 844), (1280, 720), (1600, 1000))

_OVERLAPS_JS = """
// pairs of text boxes of the figures on screen that overlap: titles, legends, axis titles and tick labels
function boxes(gd) {
  var sel = ['.gtitle', '.g-gtitle-subtitle', '.legend', '.g-xtitle', '.g-ytitle'];
  var out = [];
  for (var i = 1; i <= 9; i++) { sel.push('.g-x' + i + 'title', '.g-y' + i + 'title'); }
  sel.forEach(function (s) {
    gd.querySelectorAll(s).forEach(function (el) {
      var r = el.getBoundingClientRect();
      if (r.width > 0 && r.height > 0) { out.push({s: s, r: r}); }
    });
  });
  return out;
}
var bad = [];
document.querySelectorAll('.js-plotly-plot').forEach(function (gd) {
  var r0 = gd.getBoundingClientRect();
  if (gd.offsetParent === null || r0.bottom < 0 || r0.top > window.innerHeight) { return; }
  var b = boxes(gd);
  for (var i = 0; i < b.length; i++) {
    for (var j = i + 1; j < b.length; j++) {
      var p = b[i].r, q = b[j].r;
      var w = Math.min(p.right, q.right) - Math.max(p.left, q.left);
      var h = Math.min(p.bottom, q.bottom) - Math.max(p.top, q.top);
      if (w > 2 && h > 2 && b[i].s !== b[j].s) {
        bad.push(gd.parentElement.id + ': ' + b[i].s + ' x ' + b[j].s);
      }
    }
  }
});
return bad;
"""


def _resize(driver, width: int, height: int) -> None:
    """Make the viewport exactly ``width`` x ``height`` (the window has borders)."""
    driver.set_window_size(width, height)
    inner = driver.execute_script("return [window.innerWidth, window.innerHeight]")
    driver.set_window_size(2 * width - inner[0], 2 * height - inner[1])


def _rect(dash_duo, selector: str) -> dict:
    return dash_duo.driver.execute_script(
        "var r = document.querySelector(arguments[0]).getBoundingClientRect();"
        "return {left: r.left, right: r.right, top: r.top, bottom: r.bottom, width: r.width,"
        " height: r.height,"
        " vw: window.innerWidth, vh: window.innerHeight, sw: document.documentElement.scrollWidth};",
        selector)


def _root(dash_duo) -> str:
    return dash_duo.find_element(f"#{ids.ROOT}").get_attribute("class")


def test_the_layout_fits_a_phone_a_projector_and_a_desktop(dash_duo, tmp_path):
    dash_duo.start_server(app)
    driver = dash_duo.driver
    for width, height in SIZES:
        _resize(driver, width, height)
        open_page(dash_duo, "?y0=0.1&omega=20")
        narrow = width <= 700
        WebDriverWait(driver, TIMEOUT).until(lambda _d, n=narrow: ("narrow" in _root(dash_duo)) == n)
        wait_views(dash_duo)
        time.sleep(0.5)
        box = _rect(dash_duo, f"#{ids.FIG_TIME}")
        assert box["sw"] <= box["vw"] + 1, f"{width}: the page scrolls sideways ({box['sw']} px)"
        if width <= 700:  # a phone: the panel a closed drawer, the plots the full width
            assert "panel-closed" in _root(dash_duo)
            assert box["width"] >= 0.85 * box["vw"], box
            assert _rect(dash_duo, "#controls-panel")["right"] <= 0  # out of sight
            dash_duo.find_element(f"#{ids.PANEL_TOGGLE}").click()
            WebDriverWait(driver, TIMEOUT).until(lambda _d: _rect(dash_duo, "#controls-panel")["left"] >= -1)
            driver.save_screenshot(str(tmp_path / f"drawer-{width}x{height}.png"))
            dash_duo.find_element(f"#{ids.PANEL_CLOSE}").click()
            WebDriverWait(driver, TIMEOUT).until(lambda _d: "panel-closed" in _root(dash_duo))
        else:  # the panel can be folded away on any screen: the views take its place
            before = _rect(dash_duo, ".views")["width"]
            dash_duo.find_element(f"#{ids.PANEL_TOGGLE}").click()
            WebDriverWait(driver, TIMEOUT).until(
                lambda _d, w=before: _rect(dash_duo, ".views")["width"] > w + 200)
            dash_duo.find_element(f"#{ids.PANEL_TOGGLE}").click()
            WebDriverWait(driver, TIMEOUT).until(lambda _d: "panel-open" in _root(dash_duo))
        for graph in (ids.FIG_TIME, ids.FIG_FREQ, ids.FIG_SPEED, ids.FIG_LIFTOFF):
            show(dash_duo, graph)
            time.sleep(0.3)
            assert driver.execute_script(_OVERLAPS_JS) == [], (width, graph)
        driver.execute_script("window.scrollTo(0, 0)")
        time.sleep(0.3)
        driver.save_screenshot(str(tmp_path / f"page-{width}x{height}.png"))
    _resize(driver, 1280, 800)
    assert dash_duo.get_logs() == []


def _tokens_drawn(dash_duo) -> dict:
    return dash_duo.driver.execute_script(
        "var out = {}; document.querySelectorAll('.js-plotly-plot').forEach(function (gd) {"
        " var c = gd.closest('.card');"
        " if (c && !c.classList.contains('hidden') && gd.layout && gd.layout.meta) {"
        " out[gd.parentElement.id || gd.id] = [gd.layout.meta.token, gd.layout.font.size]; } }); return out;")


def _eventually(driver, condition, seconds: float = 10.0) -> None:
    """Wait up to ``seconds`` for ``condition(driver)``; the assertion after it says what is wrong if not."""
    try:
        WebDriverWait(driver, seconds).until(condition)
    except TimeoutException:
        pass


def test_presentation_mode_is_one_mode_for_every_view_presets_and_links(dash_duo):
    dash_duo.start_server(app)
    driver = dash_duo.driver
    _resize(driver, 1280, 720)
    open_page(dash_duo, "?y0=0.1&omega=20&present=1")
    assert "present" in _root(dash_duo) and "panel-closed" in _root(dash_duo)  # the panel folded
    assert dash_duo.find_element(f"#{ids.PRESENT} input").is_selected()
    status = status_text(dash_duo)
    assert "lift-offs" in status and " ms" not in status and "cache" not in status  # no developer details
    time_box = _rect(dash_duo, f"#{ids.FIG_TIME}")
    assert time_box["bottom"] <= time_box["vh"] + 1, time_box  # the time response fits one screen
    assert driver.execute_script(_OVERLAPS_JS) == []
    # every view, also the ones opened later, in the presentation theme
    for key in ids.VIEWS:
        dash_duo.find_element(f"#{ids.VIEW} input[value='{key}']").click()
        wait_views(dash_duo)
        WebDriverWait(driver, TIMEOUT).until(
            lambda _d: all(tok.endswith("|p") for tok, _ in _tokens_drawn(dash_duo).values()))
        drawn = _tokens_drawn(dash_duo)
        assert all(size == figures.PRESENTATION.font for _tok, size in drawn.values()), drawn
        # a card just shown is first drawn at its old width, then resized: judge the settled layout
        _eventually(driver, lambda d: d.execute_script(_OVERLAPS_JS) == [])
        assert driver.execute_script(_OVERLAPS_JS) == [], key
        assert driver.execute_script("return window.scrollY") < 5  # shown at the top
    # a preset keeps presentation mode and shows its view
    dash_duo.find_element(f"#{ids.PANEL_TOGGLE}").click()
    _preset(dash_duo, "Fig. 5").click()
    WebDriverWait(driver, TIMEOUT).until(lambda _d: dash_duo.find_element(
        f"#{ids.VIEW} input[value='phase']").is_selected())
    wait_views(dash_duo)
    assert dash_duo.find_element(f"#{ids.PRESENT} input").is_selected() and "present=1" in driver.current_url
    assert all(tok.endswith("|p") for tok, _ in _tokens_drawn(dash_duo).values())
    assert not dash_duo.find_element(f"#{ids.FIG_TIME}").is_displayed()
    # off again: every view back to the desktop theme as it comes into view
    dash_duo.find_element(f"#{ids.PRESENT} input").click()
    WebDriverWait(driver, TIMEOUT).until(lambda _d: "present" not in _root(dash_duo).split())
    for graph in ids.FIGURES:
        show(dash_duo, graph)
    drawn = _tokens_drawn(dash_duo)
    assert len(drawn) >= 5 and all(tok.endswith("|n") and size == figures.NORMAL.font
                                   for tok, size in drawn.values()), drawn
    assert "present" not in driver.current_url
    _resize(driver, 1280, 800)
    assert dash_duo.get_logs() == []


_CAMERA_JS = """
var gd = document.querySelector('#fig-phase .js-plotly-plot');
var sc = gd._fullLayout.scene._scene;
return {layout: gd.layout.scene.camera || null, now: sc.getCamera()};
"""


def _drag(driver, x: float, y: float, dx: float, dy: float, steps: int = 10) -> None:
    """Press at (x, y) in the viewport, move by (dx, dy) in steps, release: a user's drag."""
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    ab = ActionBuilder(driver)
    ab.pointer_action.move_to_location(int(x), int(y)).pointer_down().pause(0.1)
    for i in range(1, steps + 1):
        ab.pointer_action.move_to_location(int(x + dx * i / steps), int(y + dy * i / steps)).pause(0.03)
    ab.pointer_action.pointer_up()
    ab.perform()


_CAMERA_JS = """
var gd = document.querySelector('#fig-phase .js-plotly-plot');
var sc = gd._fullLayout.scene._scene, box = sc.container.getBoundingClientRect();
return {layout: gd.layout.scene.camera || null, view: Array.from(sc.glplot.camera.eye),
        box: [box.left, box.top, box.width, box.height]};
"""


def _box_settled(driver, js: str) -> dict:
    """``js``'s answer once its ``box`` has its middle well inside the viewport and has stopped moving."""
    seen: list[dict] = []

    def still(_d):
        got = driver.execute_script(js)
        left, top, width, height = got["box"]
        inner = driver.execute_script("return [window.innerWidth, window.innerHeight]")
        inside = width > 0 and height > 0 and 0 < left + width / 2 < inner[0] - 150 and \
            0 < top + height / 2 < inner[1] - 80
        ok = inside and bool(seen) and seen[-1]["box"] == got["box"]
        seen.append(got)
        return got if ok else False

    try:
        return WebDriverWait(driver, TIMEOUT, poll_frequency=0.25).until(still)
    except TimeoutException:
        boxes = [g["box"] for g in seen[-3:]]
        raise AssertionError(f"the box did not settle in the viewport: {boxes}") from None


def test_the_3d_camera_and_the_2d_zoom_survive_a_slider_change(dash_duo):
    dash_duo.start_server(app)
    driver = dash_duo.driver
    open_page(dash_duo, "?y0=0.1&omega=20")
    show(dash_duo, ids.FIG_PHASE)
    before = _box_settled(driver, _CAMERA_JS)  # a view drawn as it comes into view: its 3-D scene in place
    left, top, width, height = before["box"]
    _drag(driver, left + width / 2, top + height / 2, 100, 40)
    time.sleep(1.0)  # a redraw after the drag used to snap it back here
    turned = driver.execute_script(_CAMERA_JS)
    assert max(abs(a - b) for a, b in zip(turned["view"], before["view"], strict=True)) > 0.05
    eye = turned["layout"]["eye"]
    assert [eye["x"], eye["y"], eye["z"]] == pytest.approx(turned["view"], abs=1e-6)
    token = view_state(dash_duo)["expected"]
    dash_duo.find_element(f"#{ids.K} [role=slider]").send_keys(Keys.ARROW_RIGHT)
    wait_views(dash_duo, other_than=token)
    time.sleep(1.0)
    kept = driver.execute_script(_CAMERA_JS)
    assert kept["layout"]["eye"] == pytest.approx(eye, abs=1e-6)  # gd.layout.scene.camera: the user's
    assert kept["view"] == pytest.approx(turned["view"], abs=1e-6)  # and what the scene shows
    # the time response's zoom: drag a box, change a slider, the range stays
    show(dash_duo, ids.FIG_TIME)
    box = _rect(dash_duo, "#fig-time .nsewdrag")
    _drag(driver, box["left"] + 0.2 * box["width"], box["top"] + 0.5 * box["height"], 0.3 * box["width"], 0)
    time.sleep(0.5)
    js = "return document.querySelector('#fig-time .js-plotly-plot')._fullLayout.xaxis.range"
    zoomed = driver.execute_script(js)
    assert zoomed[1] - zoomed[0] < 3.0, zoomed
    token = view_state(dash_duo)["expected"]
    dash_duo.find_element(f"#{ids.K} [role=slider]").send_keys(Keys.ARROW_LEFT)
    wait_views(dash_duo, other_than=token)
    assert driver.execute_script(js) == pytest.approx(zoomed, abs=1e-6)
    assert dash_duo.get_logs() == []


def _in_viewport(dash_duo, element_id: str) -> bool:
    r = _rect(dash_duo, f"#{element_id}")
    return r["top"] >= -5 and r["top"] < 0.6 * r["vh"]


def test_presets_and_view_links_bring_their_figure_into_the_viewport(dash_duo):
    dash_duo.start_server(app)
    driver = dash_duo.driver
    open_page(dash_duo)
    for label, graph in (("Fig. 5", ids.FIG_PHASE), ("Figs. 9–12", ids.FIG_FREQ), ("Fig. 4", ids.FIG_TIME),
                         ("Fig. 13", ids.FIG_FREQ)):
        _preset(dash_duo, label).click()
        WebDriverWait(driver, TIMEOUT).until(lambda _d, g=graph: _in_viewport(dash_duo, g))
    open_page(dash_duo, "?y0=0.1&view=liftoff")
    WebDriverWait(driver, TIMEOUT).until(lambda _d: _in_viewport(dash_duo, ids.FIG_LIFTOFF))
    _settled(driver)
    # Read another card (scrolled there with the mouse wheel, as a reader does: a wheel event, which
    # also ends the page's own following of the card), move a slider: the page stays where the reader
    # is (the view= link scrolled once).
    driver.execute_script("window.dispatchEvent(new WheelEvent('wheel', {deltaY: -5000}));"
                          " window.scrollTo(0, 0);")
    dash_duo.find_element(f"#{ids.K} [role=slider]").send_keys(Keys.ARROW_RIGHT)
    _settled(driver)
    time.sleep(0.5)  # past the scroll's own delay
    assert driver.execute_script("return window.scrollY") < 100
    assert dash_duo.get_logs() == []


_REQUESTS_JS = """
return performance.getEntriesByType('resource')
  .filter(function (e) { return e.name.indexOf('_dash-update-component') >= 0; }).length;
"""


def _settled(driver, quiet: float = 1.5) -> None:
    """Wait until the page has sent no request to the server for ``quiet`` seconds."""
    end = time.monotonic() + TIMEOUT
    last, since = driver.execute_script(_REQUESTS_JS), time.monotonic()
    while time.monotonic() < end:
        time.sleep(0.2)
        now = driver.execute_script(_REQUESTS_JS)
        if now != last:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= quiet:
            return
    raise AssertionError("the page kept sending requests")


def _car(dash_duo) -> dict:
    return dash_duo.driver.execute_script(
        "var el = document.getElementById('car-animation'), c = document.getElementById('time-cursor');"
        "return {frame: +(el.getAttribute('data-frame') || 0), token: el.getAttribute('data-token'),"
        " text: el.querySelector('#car-time').textContent, body: el.querySelector('#car-body')"
        ".getAttribute('transform'), cursor: c ? c.getAttribute('data-t') : null,"
        " air: el.querySelectorAll('.wheel.airborne').length};")


def test_the_car_moves_in_the_browser_in_step_with_the_time_cursor(dash_duo):
    dash_duo.start_server(app)
    driver = dash_duo.driver
    open_page(dash_duo, "?y0=0.1&omega=20")
    still = _car(dash_duo)
    assert still["token"] == json_tokens(dash_duo)["car"] and "t = 0.000 s" in still["text"]
    labels = [e.get_attribute("data-control") for e in dash_duo.find_elements("#car-animation .sym")]
    assert {"m", "Ix", "k", "c", "kR", "kt", "p", "m1", "m2"} <= set(labels)  # every symbol names its control
    dash_duo.driver.execute_script(
        "document.getElementById('play').scrollIntoView({block: 'center'});")  # the car and its buttons
    _settled(driver)  # the page's own requests (which views are on screen, scrolling) are over
    requests = driver.execute_script(_REQUESTS_JS)
    dash_duo.find_element(f"#{ids.PLAY}").click()
    t0 = time.monotonic()
    time.sleep(2.0)
    moving = _car(dash_duo)
    fps = moving["frame"] / (time.monotonic() - t0)
    assert fps >= 30, fps  # at least 30 frames per second
    assert driver.execute_script(_REQUESTS_JS) == requests  # no request to the server while it plays
    assert moving["body"] != still["body"] and moving["text"] != still["text"]
    t_car = float(re.search(r"t = ([\d.]+) s", moving["text"]).group(1))
    assert abs(float(moving["cursor"]) - t_car) < 0.05  # the cursor on the time plot shows the same time
    WebDriverWait(driver, TIMEOUT).until(lambda _d: _car(dash_duo)["air"] > 0)  # a wheel in the air: marked
    dash_duo.find_element(f"#{ids.PLAY}").click()  # pause
    paused = _car(dash_duo)
    time.sleep(0.3)
    assert _car(dash_duo)["frame"] == paused["frame"]
    # scrubbing and the exaggeration factor, written on the drawing
    driver.execute_script("var s = document.getElementById('car-scrub'); s.value = '500';"
                          "s.dispatchEvent(new Event('input', {bubbles: true}));")
    assert "t = 2.500 s" in _car(dash_duo)["text"]
    dash_duo.find_element(f"#{ids.CAR_SCALE} input[value='5']").click()
    WebDriverWait(driver, TIMEOUT).until(
        lambda _d: "×5" in dash_duo.find_element("#car-scale-note").text)
    assert dash_duo.get_logs() == []


def json_tokens(dash_duo) -> dict:
    import json

    return json.loads(dash_duo.find_element(f"#{ids.VIEW_TOKENS}").get_attribute("textContent"))


def test_play_omega_steps_the_road_frequency_and_every_view_follows(dash_duo):
    dash_duo.start_server(app)
    driver = dash_duo.driver
    open_page(dash_duo, "?y0=0.1&omega=8")
    driver.execute_script("window.halfcarPlayOmega.hold = 150;")
    dash_duo.find_element(f"#{ids.PLAY_OMEGA}").click()
    steps = "return window.halfcarPlayOmega.log.length"
    WebDriverWait(driver, 120).until(lambda _d: driver.execute_script(steps) >= 12)
    dash_duo.find_element(f"#{ids.PLAY_OMEGA}").click()  # stop
    log = driver.execute_script("return window.halfcarPlayOmega.log")
    plan = driver.execute_script("return window.halfcarPlayOmega.plan.omegas")
    visited = sorted({round(s["omega"], 2) for s in log})
    assert len(visited) >= 10 and visited[0] == 1.0 and visited[-1] > 40, visited
    assert all(s["ok"] for s in log)  # every step shown
    steps = sorted(s["ms"] for s in log)
    print("play-omega step latencies [ms]:", [round(v) for v in steps])
    # (how fast a step is shown is a benchmark's question, not a test's: bench_app.py --play)
    time.sleep(1.0)  # a step under way when it was stopped is shown too
    omega = slider_value(dash_duo, ids.OMEGA)
    assert any(omega == pytest.approx(w, abs=0.01) for w in plan)
    # the markers of the frequency response and the lift-off map follow
    for graph in (ids.FIG_FREQ, ids.FIG_LIFTOFF):
        show(dash_duo, graph)
    x0 = driver.execute_script(
        "return document.querySelector('#fig-freq .js-plotly-plot').layout.shapes[0].x0")
    assert x0 == pytest.approx(omega)
    cross = driver.execute_script(
        "return document.querySelector('#fig-liftoff .js-plotly-plot').data"
        ".filter(function (t) { return t.name === 'current (ω, y0)'; })[0].x[0]")
    assert cross == pytest.approx(omega)
    assert dash_duo.get_logs() == []


def test_every_control_has_a_tooltip_and_the_speed_sets_omega(dash_duo):
    dash_duo.start_server(app)
    driver = dash_duo.driver
    open_page(dash_duo)
    missing = driver.execute_script(
        "var out = []; document.querySelectorAll('#controls-panel input, #controls-panel button,"
        " #controls-panel [role=slider], .card-head input, .card-head button, .topbar input, .topbar button,"
        " .study-controls input, .study-controls button').forEach(function (el) {"
        " if (!el.closest('[title]')) { out.push(el.id || el.outerHTML.slice(0, 80)); } }); return out;")
    assert missing == []
    k = dash_duo.find_element(f"#{ids.K}").find_element(By.XPATH, "./ancestor::*[@title][1]")
    assert "k [N/m]" in k.get_attribute("title")  # symbol, unit, meaning
    # the vehicle speed sets omega by eq. 13
    dash_duo.find_element(f"#{ids.DRIVE} input").click()
    thumb = dash_duo.find_element(f"#{ids.SPEED} [role=slider]")
    for _ in range(40):
        thumb.send_keys(Keys.ARROW_RIGHT)  # 40 -> 80 km/h
    expected = 2 * 3.141592653589793 * 80 / (3.6 * 8)
    WebDriverWait(driver, TIMEOUT).until(lambda _d: abs(slider_value(dash_duo, ids.OMEGA) - expected) < 0.01)
    assert "= 17.45 rad/s" in dash_duo.find_element(f"#{ids.OMEGA_READOUT}").text
    assert "v=80" in driver.current_url
    assert dash_duo.get_logs() == []
