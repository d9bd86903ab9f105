"""Server time per slider change: the dashboard's callbacks alone, no browser, no network.

Imports ``app`` in this process with a fresh result cache (a new diskcache
directory), opens the page through Dash's own protocol (halfcar/ui/protocol.py:
layout, dependencies, the initial callbacks) and says which views are on
screen (the page's visibility store, as assets/visibility.js writes it).
Then it moves sliders as a student would -- one of ``y0, omega, k, m, c,
kR, p`` per change, to a value nobody asked for before, each change on top
of the earlier ones -- so every change is a cache miss.  Each change is
followed through its whole callback chain as dash-renderer runs it (a
callback is not run again by a chain it started), and every request to
``/_dash-update-component`` is timed around the WSGI application: Flask,
Dash, the callback, the figure and the JSON encoding of the answer -- the
server's time, without the client's decoding.

Reports per set of views on screen: how many callbacks a change triggers,
each callback's median server time, and the median / p95 / max server time
per change (wall; and the process's CPU time, which other processes on a
shared machine do not inflate), overall and by slider (a vehicle parameter or the amplitude
changes more than omega does).  The frequency view answers a new car in two
steps (halfcar/ui/views/freq.py): the change's answer (the state callback,
the linear response and S) and the fill that follows it (the steady sweep,
a background job the page starts after the answer and polls); the answer,
the fill's request (which starts the job) and the job's own wall time are
reported apart -- the answer is what the target is about, the job is the
time the steady state itself takes.  ``--profile`` adds the functions that took
the time (cProfile, cumulative).

Usage::

    python benchmarks/bench_server.py                         # time; time,phase; freq
    python benchmarks/bench_server.py --views time --views freq --changes 40
    python benchmarks/bench_server.py --views time,phase --profile 30
    python benchmarks/bench_server.py --url http://127.0.0.1:8050   # a live server (then the times
                                                                      # include the loopback round trip)

Targets (issue 11, item 5; 2-core machine): median <= 25 ms per change with the
time response on screen, <= 60 ms with the frequency response on screen,
cache misses both (the change's answer; the fill comes after it).
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import io
import json
import os
import pstats
import random
import statistics
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the server sets it (app.py), before numpy loads

from halfcar.ui.protocol import DashSession, flask_transport, http_transport  # noqa: E402

#: The sliders a student moves and their ranges (inside the dashboard's limits), as benchmarks/load.py.
RANGES = {"y0": (0.005, 0.15), "omega": (2.0, 90.0), "k": (5000.0, 40000.0), "m": (300.0, 600.0),
          "c": (500.0, 3000.0), "kR": (1000.0, 50000.0), "p": (0.3, 0.5)}
DEFAULT_VIEWS = ("time", "time,phase", "freq")


#: The frequency view's second step (halfcar/ui/views/freq.py: on_freq_fill): not part of the answer.
FILL = "fill"


def _name(dep: dict) -> str:
    """A short name of a callback: the state callback, the frequency view's fill, or its first output."""
    out = dep["output"]
    if "params-store.data" in out:
        return "state"
    if out == "freq-filled.data":
        return FILL
    first = out[2:].split("...")[0] if out.startswith("..") else out
    return first


class Timed:
    """WSGI middleware: the wall time and the process CPU time of every request to the callback route."""

    def __init__(self, wsgi):
        self.wsgi = wsgi
        self.seconds: list[float] = []
        self.cpu: list[float] = []

    def __call__(self, environ, start_response):
        if not environ.get("PATH_INFO", "").endswith("/_dash-update-component"):
            return self.wsgi(environ, start_response)
        start, cpu = time.perf_counter(), time.process_time()
        body = b"".join(self.wsgi(environ, start_response))  # Flask answers buffered: this is all of it
        self.seconds.append(time.perf_counter() - start)
        self.cpu.append(time.process_time() - cpu)
        return [body]


def _p(values: list[float], q: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, int(q * (len(s) - 1) + 0.5))] if s else float("nan")


def run_views(send, timed: Timed | None, views: list[str], changes: int, seed: int,
              profile: cProfile.Profile | None) -> dict:
    """Open the page with ``views`` on screen and time ``changes`` slider changes (all cache misses)."""
    rng = random.Random(seed)
    session = DashSession(send)
    session.load()
    session.show(views)
    names = {id(d): _name(d) for d in session.deps}
    rows = []
    for _ in range(changes):
        control = rng.choice(list(RANGES))
        lo, hi = RANGES[control]
        value = float(f"{lo + (hi - lo) * rng.random():.6g}")  # 6 digits: a value nobody asked for
        before = len(timed.seconds) if timed else 0
        n_calls, jobs_before = len(session.calls), len(session.history)
        if profile is not None:
            profile.enable()
        results = session.set(control, "value", value)
        if profile is not None:
            profile.disable()
        polls_from = len(timed.seconds) if timed else 0
        session.wait(timeout=300, interval=0.01)  # the fill's job, in a process of its own
        if timed:  # its polls are not the server's time for the change: drop them
            del timed.seconds[polls_from:], timed.cpu[polls_from:]
        del session.calls[n_calls + len(results):], session.posted[n_calls + len(results):]
        jobs = [j.done - j.started for j in session.history[jobs_before:] if j.done is not None]
        bad = [r for r in results if r.status not in (200, 204)]
        if bad:
            raise SystemExit(f"{control}={value}: HTTP {[r.status for r in bad]}")
        server = timed.seconds[before:] if timed else [r.seconds for r in results]
        cpu = timed.cpu[before:] if timed else [float("nan")] * len(results)
        posted = session.posted[n_calls:]
        rows.append({"control": control, "value": value, "cpu": sum(cpu), "jobs": jobs,
                     "calls": [(names.get(id(d), _name(d)), s, c)
                               for d, s, c in zip(posted, server, cpu, strict=True)]})
    return {"views": views, "rows": rows}


def _line(label: str, wall: list[float], cpu: list[float]) -> str:
    return (f"  {label}: median {1e3 * statistics.median(wall):.1f} ms, p95 {1e3 * _p(wall, 0.95):.1f} ms, "
            f"max {1e3 * max(wall):.1f} ms (CPU time of the process: median "
            f"{1e3 * statistics.median(cpu):.1f} ms, p95 {1e3 * _p(cpu, 0.95):.1f} ms)")


def _stats(prefix: str, wall: list[float], cpu: list[float]) -> dict:
    if not wall:
        return {}
    return {f"{prefix}median_ms": 1e3 * statistics.median(wall), f"{prefix}p95_ms": 1e3 * _p(wall, 0.95),
            f"{prefix}max_ms": 1e3 * max(wall), f"{prefix}cpu_median_ms": 1e3 * statistics.median(cpu),
            f"{prefix}cpu_p95_ms": 1e3 * _p(cpu, 0.95)}


def report(result: dict) -> dict:
    """Print and return the summary of one set of views: the change's answer and the fill apart."""
    rows = result["rows"]
    totals = [sum(s for _, s, _ in r["calls"]) for r in rows]
    answers = [sum(s for name, s, _ in r["calls"] if name != FILL) for r in rows]
    answers_cpu = [sum(c for name, _, c in r["calls"] if name != FILL) for r in rows]
    filled = [r for r in rows if any(name == FILL for name, _, _ in r["calls"])]
    fills = [sum(s for name, s, _ in r["calls"] if name == FILL) for r in filled]
    fills_cpu = [sum(c for name, _, c in r["calls"] if name == FILL) for r in filled]
    per_call: dict[str, list[float]] = defaultdict(list)
    for r in rows:
        for name, s, _ in r["calls"]:
            per_call[name].append(s)
    counts = sorted({len(r["calls"]) for r in rows})
    by_control: dict[str, list[float]] = defaultdict(list)
    for r, t in zip(rows, answers, strict=True):
        by_control[r["control"]].append(t)
    views = ",".join(result["views"])
    print(f"\nviews on screen: {views} — {len(rows)} changes, all cache misses")
    print(f"  callbacks per change: {' or '.join(map(str, counts))}")
    for name, ts in per_call.items():
        print(f"    {name:<18} {len(ts):>3}x  median {1e3 * statistics.median(ts):7.1f} ms, "
              f"p95 {1e3 * _p(ts, 0.95):7.1f} ms")
    cpu = [r["cpu"] for r in rows]
    print(_line("server time per change, the answer", answers, answers_cpu))
    jobs = [t for r in rows for t in r["jobs"]]
    if fills:
        print(_line(f"the fill's request that follows ({len(fills)} of the {len(rows)} changes: it starts "
                    "the job)", fills, fills_cpu))
        print(_line("answer and fill's request together, per change", totals, cpu))
    if jobs:
        print(f"  the fill's job (a process of its own, start to result as the page polls it): median "
              f"{1e3 * statistics.median(jobs):.0f} ms, p95 {1e3 * _p(jobs, 0.95):.0f} ms ({len(jobs)} jobs)")
    print("  the answer by slider: " + "; ".join(f"{c} {1e3 * statistics.median(t):.1f} ms ({len(t)})"
                                                 for c, t in sorted(by_control.items())))
    return {"views": views, "changes": len(rows), "callbacks_per_change": counts,
            **_stats("answer_", answers, answers_cpu), "fills": len(fills),
            **_stats("fill_", fills, fills_cpu),
            "fill_job_median_ms": 1e3 * statistics.median(jobs) if jobs else None,
            # answer and fill together (the server time of a change before the fill was split off)
            "median_ms": 1e3 * statistics.median(totals), "p95_ms": 1e3 * _p(totals, 0.95),
            "max_ms": 1e3 * max(totals), "cpu_median_ms": 1e3 * statistics.median(cpu),
            "cpu_p95_ms": 1e3 * _p(cpu, 0.95),
            "per_callback_median_ms": {k: 1e3 * statistics.median(v) for k, v in per_call.items()},
            "answer_by_slider_median_ms": {k: 1e3 * statistics.median(v) for k, v in by_control.items()}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", action="append",
                        help="views on screen, comma-separated (repeatable); default: "
                             + "; ".join(DEFAULT_VIEWS))
    parser.add_argument("--changes", type=int, default=40, help="slider changes per set of views")
    parser.add_argument("--warmup", type=int, default=8, help="changes first, not counted (compiled paths)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--url", help="a live server instead of this process (times include the round trip)")
    parser.add_argument("--profile", type=int, metavar="N", help="print the N costliest functions (cProfile)")
    parser.add_argument("--json", help="write the summary here")
    args = parser.parse_args()
    timed = None
    if args.url:
        send = http_transport(args.url.rstrip("/"), timeout=120.0)
    else:
        os.environ["HALFCAR_CACHE_DIR"] = tempfile.mkdtemp(prefix="halfcar-bench-server-")
        os.environ.pop("HALFCAR_REDIS_URL", None)
        import app

        timed = Timed(app.server.wsgi_app)
        app.server.wsgi_app = timed
        send = flask_transport(app.server.test_client())
        start = time.perf_counter()
        from halfcar.warmup import warm_up

        warm_up()
        gc.collect()
        gc.freeze()  # as gunicorn.conf.py's post_worker_init does in every worker
        print(f"kernels loaded in {time.perf_counter() - start:.1f} s; "
              f"cache {os.environ['HALFCAR_CACHE_DIR']}; "
              f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    views_list = [v.split(",") for v in (args.views or DEFAULT_VIEWS)]
    summaries = []
    for i, views in enumerate(views_list):
        run_views(send, timed, views, args.warmup, 10_000 + args.seed + i, None)  # not counted
        prof = cProfile.Profile(time.process_time) if args.profile else None  # CPU time: load-proof
        result = run_views(send, timed, views, args.changes, args.seed + i, prof)
        summaries.append(report(result))
        if prof is not None:
            out = io.StringIO()
            pstats.Stats(prof, stream=out).sort_stats("cumulative").print_stats(args.profile)
            print(out.getvalue())
    if args.json:
        Path(args.json).write_text(json.dumps(summaries, indent=2))


if __name__ == "__main__":
    main()
