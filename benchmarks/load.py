"""Load and fault test: many users on gunicorn, one worker killed mid-run.

Starts ``gunicorn app:server`` (2 workers, loopback, a fresh result cache),
then runs N simulated users at once.  Each user opens the page through
Dash's own protocol (``/_dash-layout``, ``/_dash-dependencies``, the initial
callbacks) and makes M slider changes on ``/_dash-update-component``, each
followed through its whole callback chain as the browser would: a mix of
values other users also pick (cache hits), values of its own (misses) and
forged invalid values (answered with the validation message).  Halfway
through, one worker is killed with SIGKILL.

Reports requests, errors (by kind), the latency of a whole slider change
(median, p95), and the server's peak memory (master + workers, RSS).

Usage::

    python benchmarks/load.py [--users 50] [--changes 40] [--workers 2] [--no-kill]
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import psutil

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from dash_client import DashSession, http_transport  # noqa: E402

SHARED = {"y0": [0.01, 0.05, 0.1], "omega": [8.0, 20.0, 30.0], "k": [10000.0, 20000.0], "m": [420.0, 500.0]}
INVALID = ["abc", float("nan"), -1.0, 1e300, None]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(workers: int) -> tuple[subprocess.Popen, str, float]:
    port = free_port()
    env = dict(
        os.environ,
        HALFCAR_BIND=f"127.0.0.1:{port}",
        WEB_CONCURRENCY=str(workers),
        HALFCAR_CACHE_DIR=tempfile.mkdtemp(prefix="halfcar-load-"),
    )
    env.pop("HALFCAR_REDIS_URL", None)
    gunicorn = Path(sys.executable).with_name("gunicorn")
    start = time.monotonic()
    proc = subprocess.Popen(
        [str(gunicorn), "app:server"], cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    base = f"http://127.0.0.1:{port}"
    send = http_transport(base, timeout=5.0)
    while True:
        try:
            if send("GET", "/", None)[0] == 200:
                break
        except (urllib.error.URLError, ConnectionError, TimeoutError, OSError):
            pass
        if time.monotonic() - start > 120:
            raise SystemExit("server did not start")
        time.sleep(0.05)
    return proc, base, time.monotonic() - start


class Stats:
    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.requests = 0
        self.errors_valid = 0
        self.lost_in_flight = 0
        self.invalid_answered = 0
        self.invalid_unanswered = 0
        self.change_seconds: list[float] = []

    def add(self, **kw) -> None:
        with self.lock:
            for key, value in kw.items():
                if key == "change_seconds":
                    self.change_seconds.append(value)
                else:
                    setattr(self, key, getattr(self, key) + value)


def user(base: str, changes: int, seed: int, stats: Stats, kill_at: threading.Event) -> None:
    rng = random.Random(seed)
    session = DashSession(http_transport(base, timeout=60.0))
    for attempt in range(3):
        try:
            session.load()
            break
        except (urllib.error.URLError, ConnectionError, OSError, AssertionError):
            stats.add(lost_in_flight=1)
            time.sleep(0.2 * (attempt + 1))
    else:
        return
    stats.add(requests=len(session.calls))
    for i in range(changes):
        control = rng.choice(list(SHARED))
        kind = rng.random()
        try:
            if kind < 0.1:  # forged invalid value at the raw endpoint
                results = session.forge(control, "value", rng.choice(INVALID))
                stats.add(requests=len(results))
                ok = all(r.status in (200, 204) for r in results) and any(
                    "params-store" in str(r.body) for r in results
                )
                stats.add(invalid_answered=int(ok), invalid_unanswered=int(not ok))
                continue
            if kind < 0.6:
                value = rng.choice(SHARED[control])
            else:  # a value of this user's own: a cache miss
                lo, hi = min(SHARED[control]), max(SHARED[control])
                value = round(lo + (hi - lo) * rng.random(), 6)
            start = time.perf_counter()
            results = session.set(control, "value", value)
            elapsed = time.perf_counter() - start
            bad = [r for r in results if r.status not in (200, 204)]
            stats.add(requests=len(results), errors_valid=len(bad))
            if not bad:
                stats.add(change_seconds=elapsed)
        except (urllib.error.URLError, ConnectionError, OSError):
            # the worker serving this request was killed: lost in flight
            stats.add(lost_in_flight=1)
        if i == changes // 2:
            kill_at.set()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--users", type=int, default=50)
    parser.add_argument("--changes", type=int, default=40)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-kill", action="store_true")
    args = parser.parse_args()

    proc, base, startup = start_server(args.workers)
    master = psutil.Process(proc.pid)
    peak = 0
    stop = threading.Event()
    kill_at = threading.Event()
    killed = []

    def sample_memory() -> None:
        nonlocal peak
        while not stop.is_set():
            try:
                procs = [master, *master.children(recursive=True)]
                peak = max(peak, sum(p.memory_info().rss for p in procs))
            except psutil.Error:
                pass
            if kill_at.is_set() and not killed and not args.no_kill:
                victim = master.children()[0]
                killed.append(victim.pid)
                os.kill(victim.pid, signal.SIGKILL)
            time.sleep(0.05)

    sampler = threading.Thread(target=sample_memory, daemon=True)
    sampler.start()
    stats = Stats()
    start = time.perf_counter()
    try:
        with ThreadPoolExecutor(args.users) as pool:
            for seed in range(args.users):
                pool.submit(user, base, args.changes, seed, stats, kill_at)
        wall = time.perf_counter() - start
        # the cache stayed consistent: a repeated parameter set is still served
        check = DashSession(http_transport(base))
        check.load()
        after = [r.status for r in check.set("y0", "value", 0.1)]
    finally:
        stop.set()
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)

    lat = sorted(stats.change_seconds)
    p95 = lat[int(0.95 * (len(lat) - 1))] if lat else float("nan")
    print(f"server start to first page: {startup:.2f} s")
    print(f"{args.users} users x {args.changes} changes, {args.workers} workers, wall {wall:.1f} s")
    print(f"requests: {stats.requests}")
    print(f"errors on valid input: {stats.errors_valid}")
    print(
        f"invalid values answered with the validation message: {stats.invalid_answered}, "
        f"not answered: {stats.invalid_unanswered}"
    )
    print(f"lost in flight (worker killed: {killed or 'none'}): {stats.lost_in_flight}")
    print(
        f"slider change, whole callback chain: median {statistics.median(lat) * 1e3:.0f} ms, "
        f"p95 {p95 * 1e3:.0f} ms, max {lat[-1] * 1e3:.0f} ms over {len(lat)} changes"
    )
    print(f"server peak memory (master + workers, RSS): {peak / 2**20:.0f} MiB")
    print(f"after the run: {after}")


if __name__ == "__main__":
    main()
