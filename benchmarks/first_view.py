"""Time to the first painted view: poll a URL until the server answers, then load it in headless Chromium.

Prints, from this script's start, when the server first answered ``/healthz``
and when the page's first figure was painted (an SVG plot with its title
drawn), and the page load alone.  Used for the fresh-clone measurement in
docs/operations.md::

    git clone /work/main /tmp/fresh && cd /tmp/fresh && (time make app) &
    .venv/bin/python benchmarks/first_view.py http://127.0.0.1:8050/ --timeout 300
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url", nargs="?", default="http://127.0.0.1:8050/")
    parser.add_argument("--timeout", type=float, default=300.0, help="give up after this long [s]")
    parser.add_argument("--screenshot", help="save a PNG of the painted page here")
    args = parser.parse_args()

    from conftest import pytest_setup_options
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.support.ui import WebDriverWait

    start = time.monotonic()
    base = args.url.rstrip("/")
    while True:
        try:
            urllib.request.urlopen(base + "/healthz", timeout=2).close()
            break
        except (urllib.error.URLError, ConnectionError, TimeoutError, OSError):
            if time.monotonic() - start > args.timeout:
                raise SystemExit("the server never answered") from None
            time.sleep(0.1)
    ready = time.monotonic() - start
    print(f"server answering: {ready:.1f} s", flush=True)
    driver_path = os.environ.get("SE_CHROMEDRIVER") or shutil.which("chromedriver")
    driver = webdriver.Chrome(options=pytest_setup_options(), service=Service(driver_path))
    try:
        load = time.monotonic()
        driver.get(args.url)
        WebDriverWait(driver, args.timeout, poll_frequency=0.05).until(
            lambda d: d.execute_script(
                "return [...document.querySelectorAll('.js-plotly-plot')].some("
                "p => p.querySelector('.main-svg .gtitle') && p.offsetParent !== null)"))
        painted = time.monotonic()
        if args.screenshot:
            driver.save_screenshot(args.screenshot)
    finally:
        driver.quit()
    print(f"first view painted: {painted - start:.1f} s after start, {painted - load:.2f} s after the "
          f"page was requested")


if __name__ == "__main__":
    main()
