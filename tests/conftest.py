"""Shared test configuration: headless Chromium options for dash[testing]'s browser fixtures.

The machine has no network, so Chromium runs headless with its background
networking (updates, sync, safe browsing) switched off; Selenium uses the
Debian chromedriver instead of downloading one.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # `pytest` as well as `python -m pytest` can import app.py and halfcar
    sys.path.insert(0, str(ROOT))

# The test workers (pytest-xdist) share the job directory, so its job slots: enough for both to run jobs.
os.environ.setdefault("HALFCAR_JOB_SLOTS", "4")

if "SE_CHROMEDRIVER" not in os.environ and shutil.which("chromedriver"):
    os.environ["SE_CHROMEDRIVER"] = shutil.which("chromedriver")

CHROME_ARGS = (
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--enable-unsafe-swiftshader",
    "--window-size=1280,800",
)


def pytest_setup_options():
    """ChromeOptions for dash_duo (headless whether or not --headless is given)."""
    from selenium.webdriver.chrome.options import Options

    options = Options()
    for arg in CHROME_ARGS:
        options.add_argument(arg)
    for binary in ("/usr/bin/chromium", "/usr/bin/chromium-browser"):
        if os.path.exists(binary) and "DASH_TEST_CHROMEPATH" not in os.environ:
            options.binary_location = binary
            break
    return options


@pytest.fixture(scope="session")
def _kernels_compiled():
    """Every kernel the dashboard uses, compiled once (as `make app` does before it listens).

    On a fresh clone numba compiles them here, not inside a page load that a
    browser test waits on with a timeout.
    """
    from halfcar.warmup import warm_up

    warm_up()


@pytest.fixture(autouse=True)
def _browser_tests_start_warm(request):
    if "dash_duo" in request.fixturenames:
        request.getfixturevalue("_kernels_compiled")
