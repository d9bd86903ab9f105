"""The road selector and the ride view end to end in headless Chromium (dash_duo).

Each road type draws the ride view with no console error; the URL carries
the road and comes back; the CSV has its header block; screenshots at
1600x1000 and on a 390x844 phone (saved under pytest's tmp_path, and in
``$HALFCAR_SHOTS`` when set).
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import pytest
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import WebDriverWait
from test_app_browser import (
    TIMEOUT,
    _downloaded,
    _resize,
    _root,
    open_page,
    show,
    slider_value,
    status_text,
    wait_status,
    wait_views,
)

import halfcar
from halfcar.analysis.ride import METRICS
from halfcar.cache import ResultCache
from halfcar.ui import compute, ids

pytest.importorskip("dash.testing")

from app import app


@pytest.fixture(scope="module", autouse=True)
def warm_engine(tmp_path_factory):
    """Compile the kernels (simulate and drive) before any browser waits on them; a fresh cache."""
    compute.set_cache(ResultCache(tmp_path_factory.mktemp("ride-browser-cache")))
    halfcar.simulate(halfcar.TABLE1, halfcar.Road.equal(0.1, 20.0), t_end=1.0, samples=11)
    halfcar.drive(halfcar.TABLE1, halfcar.bump_profile(), 40.0)
    yield
    compute.set_cache(None)


def _ride_title(dash_duo) -> str:
    """The ride figure's title as one line (the figure wraps it at its width)."""
    text = dash_duo.driver.execute_script(
        "var gd = document.querySelector('#fig-ride .js-plotly-plot');"
        "return gd && gd.layout && gd.layout.title ? gd.layout.title.text : '';")
    return (text or "").replace("<br>", " ")


def _time_title(dash_duo) -> str:
    return " ".join(dash_duo.find_element(f"#{ids.FIG_TIME} .gtitle").text.split())


def _pick(dash_duo, control: str, value: str) -> None:
    box = dash_duo.find_element(f"#{control} input[value='{value}']")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", box)
    box.click()


def _shot(driver, tmp_path: Path, name: str) -> Path:
    path = tmp_path / f"{name}.png"
    driver.save_screenshot(str(path))
    if os.environ.get("HALFCAR_SHOTS"):
        shutil.copy(path, Path(os.environ["HALFCAR_SHOTS"]) / path.name)
    return path


def _metric_rows(dash_duo) -> list[str]:
    return [el.get_attribute("data-metric") for el in dash_duo.find_elements(".ride-table tbody tr")]


ROADS = (
    ("iso", "ISO 8608 class C, 200 m, seed 0"),
    ("bump", "bump 0.05 m high, 0.5 m long, under both wheels"),
    ("pothole", "pothole 0.05 m deep, 0.5 m long, under the left wheel"),
    ("sine", "sine road, y0 = 0.01 m, ω = 8 rad/s"),
)


def test_each_road_of_the_selector_draws_the_ride_view(dash_duo, tmp_path):
    dash_duo.start_server(app)
    _resize(dash_duo.driver, 1600, 1000)
    open_page(dash_duo)
    token = show(dash_duo, ids.FIG_RIDE)
    assert "sine road" in _ride_title(dash_duo)
    for kind, words in ROADS:
        _pick(dash_duo, ids.ROAD, kind)
        token = wait_views(dash_duo, other_than=token)
        show(dash_duo, ids.FIG_RIDE)
        WebDriverWait(dash_duo.driver, TIMEOUT).until(lambda _d, w=words: w in _ride_title(dash_duo))
        # every metric of RideMetrics in the table, each with its unit and its definition as the tooltip
        assert _metric_rows(dash_duo) == list(METRICS)
        first = dash_duo.find_element(".ride-table tbody tr")
        assert METRICS["rms_body_acc"][1] in first.get_attribute("title")
        assert first.find_elements("css selector", "td")[2].text == "m/s²"  # the value spans left and right
        # only the selected road's inputs are on show
        shown = {k: dash_duo.find_element(f".road-select .road-{k}").is_displayed()
                 for k in ("sine", "iso", "bump", "pothole")}
        assert shown == {k: k == kind for k in shown}, shown
        # the line language in the browser: forces solid, limits dash-dotted, the unweighted spectra dotted
        dashes = dash_duo.driver.execute_script(
            "var gd = document.querySelector('#fig-ride .js-plotly-plot');"
            "var of = function (n) { return gd.data.filter(function (t) { return t.name === n; })"
            ".map(function (t) { return t.line.dash || 'solid'; }); };"
            "return [of('tyre force F1'), of('static load W1'), of('unweighted'), of('Wk-weighted')];")
        assert dashes == [["solid"], ["dashdot"], ["dot", "dot"], ["solid"]], (kind, dashes)
        if kind == "bump":
            _shot(dash_duo.driver, tmp_path, "ride-bump-1600x1000")
    assert f"{ids.ROAD}=" not in dash_duo.driver.current_url  # back on the default road
    assert dash_duo.get_logs() == []


def test_the_url_carries_the_road_and_bad_values_fall_back(dash_duo):
    dash_duo.start_server(app)
    query = "?lag=1.570796327&road=iso&speed=60&class=E&length=300&seed=5&tracks=independent&rattle=0.05"
    open_page(dash_duo, query)
    show(dash_duo, ids.FIG_RIDE)
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: "class E, 300 m, seed 5, independent tracks, at 60 km/h" in _ride_title(dash_duo))
    url = dash_duo.driver.current_url
    for pair in ("road=iso", "speed=60", "class=E", "length=300", "seed=5", "tracks=independent",
                 "rattle=0.05", "lag=1.570796327"):
        assert pair in url, (pair, url)
    assert slider_value(dash_duo, ids.RIDE_SPEED) == 60
    assert slider_value(dash_duo, ids.LAG) == pytest.approx(1.5707963, abs=1e-6)
    assert dash_duo.find_element(f"#{ids.ISO_CLASS} input[value='E']").is_selected()
    assert "±0.05 m" in dash_duo.find_element(f"#{ids.RIDE_TABLE}").text
    assert "right lags by 1.57 rad" in _time_title(dash_duo)
    # a control changed in the page goes into the URL; the link reproduces the page
    token = wait_views(dash_duo)
    _pick(dash_duo, ids.TRACKS, "correlated")
    wait_views(dash_duo, other_than=token)
    WebDriverWait(dash_duo.driver, TIMEOUT).until(lambda _d: "correlated tracks" in _ride_title(dash_duo))
    assert "tracks=" not in dash_duo.driver.current_url  # the default is not written
    link = dash_duo.driver.current_url
    open_page(dash_duo, "?" + link.split("?", 1)[1])
    show(dash_duo, ids.FIG_RIDE)
    WebDriverWait(dash_duo.driver, TIMEOUT).until(lambda _d: "correlated tracks" in _ride_title(dash_duo))
    # bad values: reported in the status line, replaced by the defaults, never a traceback
    open_page(dash_duo, "?road=moon&speed=fast&class=Z&seed=-3&lag=9&rattle=abc&bump_h=2")
    wait_status(dash_duo, r"URL: .*road=moon")
    text = status_text(dash_duo)
    for bad in ("speed=fast", "class=Z", "seed=-3", "lag=9", "rattle=abc", "bump_h=2"):
        assert bad in text, bad
    show(dash_duo, ids.FIG_RIDE)
    assert "sine road" in _ride_title(dash_duo)
    assert "road=moon" not in dash_duo.driver.current_url
    # a road the dashboard does not drive (12 minutes at 5 km/h): the ride view says why, the others draw
    open_page(dash_duo, "?road=iso&speed=5&length=1000")
    wait_status(dash_duo, r"Road of the ride view: .*over the dashboard's limit of 60 s")
    show(dash_duo, ids.FIG_RIDE)
    assert "over the dashboard's limit" in dash_duo.find_element(f"#{ids.FIG_RIDE} .annotation-text").text
    assert "Time response" in dash_duo.find_element(f"#{ids.FIG_TIME} .gtitle").text
    assert dash_duo.get_logs() == []


def test_the_rattle_space_and_the_phase_lag_controls(dash_duo):
    dash_duo.start_server(app)
    open_page(dash_duo, "?road=bump&bump_h=0.1&speed=60")
    show(dash_duo, ids.FIG_RIDE)
    box = dash_duo.find_element(f"#{ids.RATTLE}")
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys("0.03", Keys.ENTER)
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: "±0.03 m" in dash_duo.find_element(f"#{ids.RIDE_TABLE}").text)
    assert "rattle=0.03" in dash_duo.driver.current_url
    limits = dash_duo.driver.execute_script(
        "var gd = document.querySelector('#fig-ride .js-plotly-plot');"
        "return gd.data.filter(function (t) { return t.name === 'rattle space ±r'; })"
        ".map(function (t) { return t.y[0]; });")
    assert limits == [pytest.approx(0.03), pytest.approx(-0.03)]
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys("-1", Keys.ENTER)  # refused: the default, and a note under the figure
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: "The rattle space must be" in dash_duo.find_element(f"#{ids.RIDE_TABLE}").text)
    # the phase lag slider: a keyboard step is 5 degrees, and the time response shows it
    thumb = dash_duo.find_element(f"#{ids.LAG} [role=slider]")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", thumb)
    token = wait_views(dash_duo)
    thumb.send_keys(Keys.ARROW_RIGHT)
    wait_views(dash_duo, other_than=token)
    assert "lag=0.08726646" in dash_duo.driver.current_url
    show(dash_duo, ids.FIG_TIME)
    assert "right lags by 0.0873 rad" in _time_title(dash_duo)
    assert dash_duo.get_logs() == []


def test_the_ride_csv_has_the_parameter_header(dash_duo):
    dash_duo.start_server(app)
    folder = Path(dash_duo.download_path)
    dash_duo.driver.execute_cdp_cmd("Page.setDownloadBehavior",
                                    {"behavior": "allow", "downloadPath": str(folder)})
    open_page(dash_duo, "?road=iso&length=100&k=15000")
    show(dash_duo, ids.FIG_RIDE)
    button = dash_duo.find_element(f"#{ids.DOWNLOAD_RIDE_BTN}")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", button)
    button.click()
    path = WebDriverWait(dash_duo.driver, TIMEOUT).until(_downloaded(folder, "halfcar_ride_iso"))
    lines = path.read_text().splitlines()
    head = [x for x in lines if x.startswith("#")]
    assert head[0] == f"# halfcar {halfcar.__version__}"
    assert "# k = 15000.0 [N/m]" in head and "# kt = 200000.0 [N/m]" in head
    road = "# road: ISO 8608 class C, 100 m, dx 0.05 m, seed 0, correlated tracks"
    assert any(x.startswith(road) for x in head)
    assert "# speed: 80.0 km/h" in head and "# rattle space: 0.08 m" in head
    assert {x.split(" = ")[0][len("# metric "):] for x in head if x.startswith("# metric ")} == set(METRICS)
    columns = lines[len(head)].split(",")
    assert columns == ["t", "xr1", "xr2", "F1", "F2", "d1", "d2", "x_ddot", "phi_ddot", "x_ddot_wk",
                       "phi_ddot_we", "I1", "I2"]
    rows = lines[len(head) + 1:]
    assert len(rows) > 100 * 3.6 / 80 * 400  # every sample of the 4.5 s drive (at least 400 per second)
    assert dash_duo.get_logs() == []


def test_the_ride_view_on_a_desktop_and_a_phone(dash_duo, tmp_path):
    dash_duo.start_server(app)
    driver = dash_duo.driver
    for width, height in ((1600, 1000), (390, 844)):
        _resize(driver, width, height)
        open_page(dash_duo, "?road=iso&class=D")
        WebDriverWait(driver, TIMEOUT).until(lambda _d, n=width < 700: ("narrow" in _root(dash_duo)) == n)
        show(dash_duo, ids.FIG_RIDE)
        time.sleep(0.5)
        box = driver.execute_script(
            "var r = document.getElementById(arguments[0]).getBoundingClientRect();"
            "return [r.width, window.innerWidth, document.documentElement.scrollWidth];", ids.FIG_RIDE)
        assert box[2] <= box[1] + 1, f"{width}: the page scrolls sideways"
        if width < 700:
            assert box[0] >= 0.85 * box[1]
            # no hover on a phone: each metric's definition is written under its name
            assert dash_duo.find_element(".ride-table .def-inline").is_displayed()
        dash_duo.driver.execute_script(
            "document.getElementById(arguments[0]).scrollIntoView({block: 'start'});", ids.FIG_RIDE)
        time.sleep(0.3)
        _shot(driver, tmp_path, f"ride-{width}x{height}")
        table = dash_duo.find_element(f"#{ids.RIDE_TABLE}")
        driver.execute_script("arguments[0].scrollIntoView({block: 'start'});", table)
        time.sleep(0.3)
        _shot(driver, tmp_path, f"ride-table-{width}x{height}")
        if width < 700:  # the road selector in the drawer
            dash_duo.find_element(f"#{ids.PANEL_TOGGLE}").click()
            sel = dash_duo.find_element(f"#{ids.ROAD_SELECT}")
            driver.execute_script("arguments[0].scrollIntoView({block: 'start'});", sel)
            time.sleep(0.5)
            _shot(driver, tmp_path, f"road-selector-{width}x{height}")
        else:
            sel = dash_duo.find_element(f"#{ids.ROAD_SELECT}")
            driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", sel)
            time.sleep(0.3)
            _shot(driver, tmp_path, f"road-selector-{width}x{height}")
    # presentation mode with the ride view selected
    _resize(driver, 1600, 1000)
    open_page(dash_duo, "?road=bump&present=1&view=ride")
    wait_views(dash_duo)
    time.sleep(0.5)
    size = driver.execute_script(
        "return document.querySelector('#fig-ride .js-plotly-plot').layout.font.size;")
    assert size == 17
    _shot(driver, tmp_path, "ride-present-1600x1000")
    assert dash_duo.get_logs() == []
