"""A/B comparison, export and copy link end to end in headless Chromium (dash[testing]'s dash_duo)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import WebDriverWait

import halfcar
from halfcar.cache import ResultCache
from halfcar.ui import compute, ids

pytest.importorskip("dash.testing")

from test_app_browser import TIMEOUT, open_page, save_full_page, show, wait_views

from app import app


@pytest.fixture(scope="module", autouse=True)
def warm_engine(tmp_path_factory):
    """Compile the kernels before any browser waits on them; use a fresh on-disk cache."""
    compute.set_cache(ResultCache(tmp_path_factory.mktemp("compare-cache")))
    halfcar.simulate(halfcar.TABLE1, halfcar.Road.equal(0.1, 20.0), t_end=1.0, samples=11)
    yield
    compute.set_cache(None)


_GHOSTS_JS = """
var gd = document.querySelector('#' + arguments[0] + ' .js-plotly-plot');
if (!gd || !gd.data) { return null; }
return gd.data.filter(function (t) { return t.legendgroup === 'baseline'; }).length;
"""


def ghosts(dash_duo, figure_id: str) -> int | None:
    return dash_duo.driver.execute_script(_GHOSTS_JS, figure_id)


def url(dash_duo) -> str:
    return dash_duo.driver.current_url


def _file(folder: Path, name: str):
    def ready(_driver):
        path = folder / name
        return path if path.exists() and path.stat().st_size > 0 else False

    return ready


def export(dash_duo, figure_id: str, fmt: str) -> None:
    """Click the PNG or SVG button in the head of the card of ``figure_id``."""
    button = dash_duo.driver.find_element(
        By.XPATH, f"//div[@id='{figure_id}']/ancestor::section//button[@data-format='{fmt}']")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", button)
    button.click()


def test_pin_compare_export_and_copy_link(dash_duo, tmp_path):
    dash_duo.start_server(app)
    folder = Path(dash_duo.download_path)
    dash_duo.driver.execute_cdp_cmd("Page.setDownloadBehavior",
                                    {"behavior": "allow", "downloadPath": str(folder)})
    open_page(dash_duo, "?y0=0.1&omega=20")
    assert ghosts(dash_duo, ids.FIG_TIME) == 0
    assert "Nothing pinned" in dash_duo.find_element(f"#{ids.PIN_NOTE}").text
    assert dash_duo.find_element(f"#{ids.UNPIN}").get_attribute("disabled")
    # pin, then move k: the URL carries the baseline, the views draw it in grey
    dash_duo.find_element(f"#{ids.PIN}").click()
    WebDriverWait(dash_duo.driver, TIMEOUT).until(lambda _d: "base=y0:0.1,omega:20" in url(dash_duo))
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: "Pinned" in dash_duo.find_element(f"#{ids.PIN_NOTE}").text)
    pinned = wait_views(dash_duo)
    assert ghosts(dash_duo, ids.FIG_TIME) > 0  # the current design is the baseline: they coincide
    thumb = dash_duo.find_element(f"#{ids.K} [role=slider]")
    for _ in range(6):
        thumb.send_keys(Keys.ARROW_RIGHT)
    WebDriverWait(dash_duo.driver, TIMEOUT).until(lambda _d: "k=13000" in url(dash_duo))
    wait_views(dash_duo, other_than=pinned)
    assert url(dash_duo).endswith("&base=y0:0.1,omega:20")
    assert ghosts(dash_duo, ids.FIG_TIME) >= 6  # x1, x2, their indicators, x, roll
    show(dash_duo, ids.FIG_FREQ)
    WebDriverWait(dash_duo.driver, TIMEOUT).until(lambda _d: (ghosts(dash_duo, ids.FIG_FREQ) or 0) >= 8)
    assert "baseline (pinned design)" in dash_duo.find_element(f"#{ids.FIG_FREQ} .legend").text
    dash_duo.driver.save_screenshot(str(tmp_path / "freq-ghost.png"))
    # the table: every row with a change, the peaks changed
    show(dash_duo, ids.COMPARE_TABLE)
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: dash_duo.find_elements(f"#{ids.COMPARE_TABLE} td.delta[data-key=peak_x]"))
    delta = dash_duo.find_element(f"#{ids.COMPARE_TABLE} td.delta[data-key=peak_x]").text
    assert re.fullmatch(r"[+−]\d[\d.e+−]*", delta) and float(delta.replace("−", "-")) != 0.0
    assert "k: 10000 → 13000 N/m" in dash_duo.find_element(f"#{ids.COMPARE_TABLE}").text
    rows = dash_duo.find_elements(f"#{ids.COMPARE_TABLE} tbody tr")
    assert len(rows) == 18 and all(r.find_elements(By.CSS_SELECTOR, "td.unit") for r in rows)
    save_full_page(dash_duo, tmp_path / "compare.png")
    # export: SVG and PNG of the time response, drawn by plotly.js in the page
    show(dash_duo, ids.FIG_TIME)
    dash_duo.driver.save_screenshot(str(tmp_path / "time-ghost.png"))
    export(dash_duo, ids.FIG_TIME, "svg")
    svg = WebDriverWait(dash_duo.driver, TIMEOUT).until(_file(folder, "halfcar-time.svg"))
    assert svg.read_text()[:200].lstrip().startswith("<svg")
    assert "baseline (pinned design)" in svg.read_text()  # the figure as shown, ghost and all
    export(dash_duo, ids.FIG_TIME, "png")
    png = WebDriverWait(dash_duo.driver, TIMEOUT).until(_file(folder, "halfcar-time.png"))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    show(dash_duo, ids.FIG_FREQ)
    export(dash_duo, ids.FIG_FREQ, "svg")
    assert WebDriverWait(dash_duo.driver, TIMEOUT).until(
        _file(folder, "halfcar-freq.svg")).read_text().lstrip().startswith("<svg")
    show(dash_duo, ids.CAR_ANIMATION)  # the moving car is an SVG drawing: saved with its styles inlined
    export(dash_duo, ids.CAR_ANIMATION, "svg")
    car = WebDriverWait(dash_duo.driver, TIMEOUT).until(_file(folder, "halfcar-car.svg")).read_text()
    assert car.startswith("<svg") and ".car-svg .tyre" in car and 'id="car-body"' in car
    export(dash_duo, ids.CAR_ANIMATION, "png")
    car_png = WebDriverWait(dash_duo.driver, TIMEOUT).until(_file(folder, "halfcar-car.png"))
    assert car_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # copy link: present, and a click copies the address (the clipboard's content is the page's URL)
    dash_duo.driver.execute_cdp_cmd("Browser.grantPermissions", {
        "origin": dash_duo.server_url, "permissions": ["clipboardReadWrite", "clipboardSanitizedWrite"]})
    copy = dash_duo.find_element(f"#{ids.COPY_LINK}")
    dash_duo.driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", copy)
    assert copy.is_displayed()
    copy.click()

    def copied(_d):
        text = dash_duo.driver.execute_async_script(
            "var done = arguments[0];"
            " navigator.clipboard.readText().then(done, function () { done(null); });")
        return text if text and "base=" in text else False

    assert WebDriverWait(dash_duo.driver, TIMEOUT).until(copied) == url(dash_duo)
    # the link restores the baseline on another page load
    link = url(dash_duo)
    open_page(dash_duo, link[link.index("?"):])
    WebDriverWait(dash_duo.driver, TIMEOUT).until(lambda _d: (ghosts(dash_duo, ids.FIG_TIME) or 0) >= 6)
    # unpin: the URL and the views lose it
    dash_duo.find_element(f"#{ids.UNPIN}").click()
    WebDriverWait(dash_duo.driver, TIMEOUT).until(lambda _d: "base=" not in url(dash_duo))
    WebDriverWait(dash_duo.driver, TIMEOUT).until(lambda _d: ghosts(dash_duo, ids.FIG_TIME) == 0)
    assert dash_duo.get_logs() == []


def test_a_bad_baseline_in_the_link_is_reported_and_dropped(dash_duo):
    dash_duo.start_server(app)
    open_page(dash_duo, "?k=12000&base=k:abc")
    WebDriverWait(dash_duo.driver, TIMEOUT).until(
        lambda _d: "dropped" in dash_duo.find_element(f"#{ids.STATUS_PARAMS}").text)
    assert "base=" not in url(dash_duo) and "k=12000" in url(dash_duo)
    assert ghosts(dash_duo, ids.FIG_TIME) == 0
    assert dash_duo.get_logs() == []
