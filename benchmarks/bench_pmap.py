"""The dashboard's periodicity map: compute time per grid size, the cached redraw, and the job's first report.

In process (the dashboard's own call, :func:`halfcar.ui.compute.periodicity_map`,
two rows at a time, each row through an empty result cache): the wall time of
each grid size of :data:`halfcar.ui.compute.PMAP_SIZES`, then the cached path
(every row looked up, the figure built: what a redraw costs).

With ``--browser``: ``app.py`` in a subprocess with an empty cache, headless
Chromium on ``?present=1&view=periodicity&pgrid=<grid>`` (the map alone on
screen), then ``--trials`` times a right-arrow press on the body-mass slider
(a new vehicle: the view asks for the job by itself), timing in the page from
the key event to the job's start (*Compute* switched off, Dash's ``running=``)
and to the first progress report on screen, and the whole job to *done*.

Run::

    .venv/bin/python benchmarks/bench_pmap.py [--sizes coarse medium fine] [--rounds 1]
    SE_CHROMEDRIVER=/usr/bin/chromedriver .venv/bin/python benchmarks/bench_pmap.py --sizes \\
        --browser [--grid coarse] [--trials 5]

Targets: progress on screen within 300 ms of the request; the default grid in "reasonable time".
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from halfcar import TABLE1  # noqa: E402
from halfcar.cache import ResultCache  # noqa: E402
from halfcar.ui import compute, ids, state  # noqa: E402
from halfcar.ui.views.periodicity import pmap_view  # noqa: E402

_TRIAL_JS = """
var done = arguments[arguments.length - 1];
var timeout = arguments[0], how = arguments[1];
var text = document.getElementById('TEXT');
var run = document.getElementById('RUN');
var thumb = document.querySelector('#MASS [role=slider]');
var out = {answered: null, started: null, progress: null, done: null, first: null};
var gd = document.querySelector('#fig-periodicity .js-plotly-plot');
var token0 = gd && gd.layout && gd.layout.meta ? gd.layout.meta.token : null;
var idle = !run.disabled;  // the previous job's running state may still be on: wait for it to go
var t0;
function check() {
  var now = performance.now() - t0;
  var tok = gd && gd.layout && gd.layout.meta ? gd.layout.meta.token : null;
  if (out.answered === null && tok !== token0) { out.answered = now; }  // the state answer drew the view
  if (!run.disabled) { idle = true; }
  if (out.started === null && idle && run.disabled) { out.started = now; }
  var t = text.textContent;
  if (out.progress === null && out.started !== null && t.indexOf(' of ') >= 0) {
    out.progress = now;
    out.first = t;
  }
  if (out.progress !== null && t.indexOf('done') === 0) { out.done = now; return done(out); }
  if (now > timeout) { return done(out); }
  requestAnimationFrame(check);
}
if (how === 'key') {
  thumb.focus();
  t0 = performance.now();
  thumb.dispatchEvent(new KeyboardEvent('keydown', {key: 'ArrowRight', code: 'ArrowRight', bubbles: true}));
} else {
  t0 = performance.now();
  run.click();
}
requestAnimationFrame(check);
""".replace("TEXT", ids.PMAP_PROGRESS_TEXT).replace("RUN", ids.PMAP_RUN).replace("MASS", ids.M)


def in_process(sizes: list[str], rounds: int) -> None:
    subs = state.split(state.assemble(state.parse_query("?y0=0.1&omega=45")[0]))
    for size in sizes:
        w, r = compute.PMAP_SIZES[size]
        times, redraw = [], []
        for _ in range(rounds):
            with tempfile.TemporaryDirectory() as tmp:
                cache = ResultCache(tmp)
                start = time.perf_counter()
                compute.periodicity_map(TABLE1, size, cache=cache)
                times.append(time.perf_counter() - start)
                compute.set_cache(cache)
                compute.onset(TABLE1), compute.rest_onset(TABLE1)  # the boundaries into this cache too
                for _ in range(5):
                    start = time.perf_counter()
                    fig, _req = pmap_view(subs["vehicle"], subs["point"], size)
                    redraw.append(time.perf_counter() - start)
                    assert fig.data[0].z is not None
                compute.set_cache(None)
        print(f"{size:7s} {w:4d} x {r:3d} = {w * r:5d} cells: compute median "
              f"{statistics.median(times):6.2f} s (n={len(times)}), cached redraw (lookup + figure) median "
              f"{1e3 * statistics.median(redraw):6.1f} ms; load {os.getloadavg()[0]:.1f}")


def _report(name: str, rows: list[dict]) -> None:
    for got in rows:
        answered = "" if got["answered"] is None else f"-> view drawn {got['answered']:6.0f} ms, "
        print(f"  {name}: {answered}-> job started {got['started']:6.0f} ms, -> first progress "
              f"{got['progress']:6.0f} ms ({got['first']!r}), -> done {got['done'] / 1e3:5.1f} s")
    for key in ("answered", "started", "progress"):
        if all(r[key] is not None for r in rows):
            median = statistics.median(r[key] for r in rows)
            print(f"  {name}: median -> {key} {median:.0f} ms (n={len(rows)})")
    print(f"  {name}: median started -> first progress "
          f"{statistics.median(r['progress'] - r['started'] for r in rows):.0f} ms")


def in_browser(grid: str, trials: int) -> None:
    from bench_app import _browser, _free_port, _wait_http

    port = _free_port()
    cache = tempfile.mkdtemp(prefix="halfcar-bench-cache-")
    env = {**os.environ, "HALFCAR_CACHE_DIR": cache}
    server = subprocess.Popen([sys.executable, str(ROOT / "app.py"), "--port", str(port)], cwd=ROOT, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    driver = None
    base = f"http://127.0.0.1:{port}/?present=1&pgrid={grid}&y0=0.1&omega=45"
    ready = "var e = document.getElementById('view-tokens'); return !!(e && e.textContent);"

    def trial(how: str) -> dict:
        time.sleep(0.5)
        got = driver.execute_async_script(_TRIAL_JS, 90_000, how)
        if None in (got["done"], got["started"], got["progress"]):
            raise RuntimeError(f"the job did not finish: {got}")
        print(f"    {how}: {got}", flush=True)
        return got

    try:
        _wait_http(f"http://127.0.0.1:{port}/")
        driver = _browser()
        driver.set_script_timeout(600)
        driver.get(base + "&view=periodicity")
        end = time.monotonic() + 600  # the first map (compiles the kernels in the job if needed)
        progress = (f"var e = document.getElementById('{ids.PMAP_PROGRESS_TEXT}'); "
                    "return e ? e.textContent : '';")
        while "done" not in driver.execute_script(progress):
            if time.monotonic() > end:
                raise RuntimeError("the first map never finished")
            time.sleep(0.2)
        # 1. a new vehicle with the map on screen: the view asks for the job in the state answer
        _report("m slider, map on screen", [trial("key") for _ in range(trials)])
        # 2. Compute pressed (the map's card hidden, so nothing else starts it), a new vehicle each time
        rows = []
        for i in range(trials):
            driver.get(base + f"&view=time&m={500 + 5 * i}")
            while not driver.execute_script(ready):
                time.sleep(0.05)
            time.sleep(1.0)
            rows.append(trial("click"))
        _report("Compute pressed", rows)
        logs = [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]
        print(f"  browser console errors: {len(logs)}; load average at the end {os.getloadavg()}")
    finally:
        if driver is not None:
            driver.quit()
        server.terminate()
        server.wait(timeout=20)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="*", default=list(compute.PMAP_SIZES),
                        help="grid sizes to time in process (none: skip)")
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--browser", action="store_true", help="time the job's first report in Chromium")
    parser.add_argument("--grid", default="coarse", choices=list(compute.PMAP_SIZES))
    parser.add_argument("--trials", type=int, default=5)
    args = parser.parse_args()
    print(f"load average at the start: {os.getloadavg()}")
    if args.sizes:
        in_process(args.sizes, args.rounds)
    if args.browser:
        in_browser(args.grid, args.trials)


if __name__ == "__main__":
    main()
