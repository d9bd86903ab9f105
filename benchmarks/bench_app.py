"""Dashboard latency: from a control change to every view updated, in headless Chromium.

Starts ``app.py`` in a subprocess with an empty result cache, opens the page in
headless Chromium and, for each of several sliders, presses the right arrow
on its thumb a few times (new parameter sets: *uncached*) and then the left
arrow as often (parameter sets seen before: *cached*).  Each change is timed
in the browser, from dispatching the key event until every figure on screen
(views off screen are drawn when they come into view) carries
the token of the parameters they depend on (``layout.meta.token``; views
whose inputs did not change are up to date as they are) and the next two
animation frames have run (so the new figures are painted).

Run::

    SE_CHROMEDRIVER=/usr/bin/chromedriver .venv/bin/python benchmarks/bench_app.py \\
        [--presses 3] [--rounds 1] [--json out.json] [--query "?present=1&view=freq&y0=0.1"] [--play] \\
        [--controls k,m,c,kR,speed]

``--query`` is the page the changes start from (default ``?y0=0.05&omega=15``,
the time response and the moving car on screen); with ``present=1&view=<key>``
one view fills the screen, so its latency is measured alone; ``--controls`` are the
sliders pressed (default ``y0,omega,k,m,kR,c``; for the ride view on a profile road
``k,m,c,kR,speed``: y0 and ω do not change its road).  ``--play`` also
times *Play ω* (assets/playomega.js): each step from setting ω to every view on
screen showing it (the runs were computed into the cache before the first step).

Targets (2-core machine): median <= 300 ms uncached, <= 100 ms cached.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from conftest import CHROME_ARGS  # noqa: E402  (the browser tests' Chromium flags)
from selenium import webdriver  # noqa: E402
from selenium.webdriver.chrome.options import Options  # noqa: E402
from selenium.webdriver.chrome.service import Service  # noqa: E402

from halfcar.ui import ids  # noqa: E402

CONTROLS = (ids.Y0, ids.OMEGA, ids.K, ids.M, ids.KR, ids.C)

# The page publishes (hidden #view-tokens) the token every view will carry once it shows the current
# parameters; a view whose inputs did not change keeps its figure and token.  One change: press a key on a
# slider thumb, then wait until the published tokens changed and every figure carries its token.
_STATE_JS = """
function viewState(figs, views) {
  var el = document.getElementById('view-tokens');
  var expected = el && el.textContent ? JSON.parse(el.textContent) : null;
  // a view off screen is drawn when it comes into view (assets/visibility.js, same 150 px margin)
  var ok = !!expected && views.every(function (v, i) {
    var el = document.getElementById(figs[i]);
    var r = el && el.offsetParent !== null ? el.getBoundingClientRect() : null;
    if (!r || r.bottom <= -150 || r.top >= window.innerHeight + 150) { return true; }
    if (el.hasAttribute('data-token')) { return el.getAttribute('data-token') === expected[v]; }  // the car
    var gd = el.querySelector('.js-plotly-plot');
    return gd && gd.layout && gd.layout.meta && gd.layout.meta.token === expected[v];
  });
  return {expected: el ? el.textContent : null, ok: ok};
}
"""

_CHANGE_JS = (
    _STATE_JS
    + """
var done = arguments[arguments.length - 1];
var control = arguments[0], key = arguments[1], figs = arguments[2], views = arguments[3];
var timeout = arguments[4];
var before = viewState(figs, views).expected;
var thumb = document.querySelector('#' + control + ' [role=slider]');
thumb.focus();
var t0 = performance.now();
thumb.dispatchEvent(new KeyboardEvent('keydown', {key: key, code: key, bubbles: true}));
function check() {
  var st = viewState(figs, views);
  if (st.ok && st.expected !== before) {
    requestAnimationFrame(function () { requestAnimationFrame(function () {
      done({ms: performance.now() - t0});
    }); });
  } else if (performance.now() - t0 > timeout) {
    done({ms: null});
  } else {
    requestAnimationFrame(check);
  }
}
requestAnimationFrame(check);
"""
)

_READY_JS = _STATE_JS + "return viewState(arguments[0], arguments[1]).ok;"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_http(url: str, timeout: float = 120.0) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            urllib.request.urlopen(url, timeout=2).read()
            return
        except OSError:
            time.sleep(0.2)
    raise RuntimeError(f"app did not answer at {url}")


def _browser() -> webdriver.Chrome:
    options = Options()
    for arg in CHROME_ARGS:
        options.add_argument(arg)
    if os.path.exists("/usr/bin/chromium"):
        options.binary_location = "/usr/bin/chromium"
    driver = os.environ.get("SE_CHROMEDRIVER", "/usr/bin/chromedriver")
    return webdriver.Chrome(service=Service(driver), options=options)


def _wait_views(driver, timeout: float = 120.0) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if driver.execute_script(_READY_JS, list(ids.FIGURES), list(ids.VIEWS)):
            return
        time.sleep(0.05)
    raise RuntimeError("views never drew")


def _summary(samples: list[float]) -> dict:
    return {
        "n": len(samples),
        "median_ms": round(statistics.median(samples), 1),
        "worst_ms": round(max(samples), 1),
        "best_ms": round(min(samples), 1),
    }


def _play_omega(driver, timeout: float = 180.0) -> dict:
    """Run Play ω once over its steps (held 300 ms each); the per-step latency summary [ms]."""
    driver.execute_script("window.halfcarPlayOmega.hold = 300;")
    driver.find_element("id", ids.PLAY_OMEGA).click()
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if not driver.execute_script("return window.halfcarPlayOmega.playing"):
            break
        time.sleep(0.2)
    log = driver.execute_script("return window.halfcarPlayOmega.log")
    return {**_summary([s["ms"] for s in log]), "visited": len({s["omega"] for s in log}),
            "shown": all(s["ok"] for s in log)}


def run(presses: int = 3, rounds: int = 1, query: str = "?y0=0.05&omega=15", play: bool = False,
        controls: tuple[str, ...] = CONTROLS) -> dict:
    """Time ``presses`` uncached and as many cached changes per control from page ``query``; the summary."""
    port = _free_port()
    cache = tempfile.mkdtemp(prefix="halfcar-bench-cache-")
    env = {**os.environ, "HALFCAR_CACHE_DIR": cache}
    server = subprocess.Popen(
        [sys.executable, str(ROOT / "app.py"), "--port", str(port)],
        cwd=ROOT,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    driver = None
    try:
        url = f"http://127.0.0.1:{port}/"
        _wait_http(url)
        driver = _browser()
        driver.set_script_timeout(120)
        # Warm-up: load once (compiles the kernels if needed, loads plotly), then start afresh.
        driver.get(url)
        _wait_views(driver)
        driver.get(url + query)
        _wait_views(driver)
        uncached: dict[str, list[float]] = {c: [] for c in controls}
        cached: dict[str, list[float]] = {c: [] for c in controls}
        for _ in range(rounds):
            for control in controls:
                for key, bucket in (("ArrowRight", uncached), ("ArrowLeft", cached)):
                    for _ in range(presses):
                        got = driver.execute_async_script(
                            _CHANGE_JS, control, key, list(ids.FIGURES), list(ids.VIEWS), 20000
                        )
                        if got["ms"] is None:
                            raise RuntimeError(f"{control} {key}: the views did not update")
                        bucket[control].append(got["ms"])
                        time.sleep(0.3)  # let the server settle between changes
        all_u = [v for vs in uncached.values() for v in vs]
        all_c = [v for vs in cached.values() for v in vs]
        extra = {"play_omega": _play_omega(driver)} if play else {}
        return {
            **extra,
            "uncached": _summary(all_u),
            "cached": _summary(all_c),
            "per_control": {
                c: {"uncached": _summary(uncached[c]), "cached": _summary(cached[c])} for c in controls
            },
        }
    finally:
        if driver is not None:
            driver.quit()
        server.terminate()
        server.wait(timeout=20)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--presses", type=int, default=3, help="changes per control and direction (default 3)"
    )
    parser.add_argument("--rounds", type=int, default=1, help="repeat the whole sequence (default 1)")
    parser.add_argument("--json", type=Path, help="also write the summary here")
    parser.add_argument("--query", default="?y0=0.05&omega=15",
                        help="URL query of the page the changes start from (default ?y0=0.05&omega=15)")
    parser.add_argument("--play", action="store_true", help="also time the steps of Play ω")
    parser.add_argument("--controls", default=",".join(CONTROLS),
                        help=f"comma-separated sliders to press (default {','.join(CONTROLS)})")
    args = parser.parse_args()
    result = run(args.presses, args.rounds, args.query, args.play, tuple(args.controls.split(",")))
    print(f"{'':10s} {'uncached median / worst [ms]':>30s} {'cached median / worst [ms]':>30s}")
    for control, r in result["per_control"].items():
        u, c = r["uncached"], r["cached"]
        print(
            f"{control:10s} {u['median_ms']:>18.1f} / {u['worst_ms']:<9.1f} {c['median_ms']:>18.1f} / "
            f"{c['worst_ms']:<9.1f}"
        )
    u, c = result["uncached"], result["cached"]
    print(
        f"{'all':10s} {u['median_ms']:>18.1f} / {u['worst_ms']:<9.1f} {c['median_ms']:>18.1f} / "
        f"{c['worst_ms']:<9.1f}   (n = {u['n']} + {c['n']})"
    )
    if "play_omega" in result:
        p = result["play_omega"]
        print(f"play ω: {p['visited']} frequencies, step median / worst {p['median_ms']:.1f} / "
              f"{p['worst_ms']:.1f} ms (all shown: {p['shown']})")
    if args.json:
        args.json.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
