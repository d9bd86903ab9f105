"""Fan-out over Celery workers: the periodicity map and a design study with 1 and 2 local workers.

Starts Debian's redis-server on a free loopback port and N compute-only
Celery workers (``celery -A halfcar.fanout:worker_app worker --concurrency 1``),
empties Redis before every run (every piece is computed, none comes from the
shared cache), and times :func:`halfcar.fanout.periodicity_map` and
:func:`halfcar.fanout.parameter_study` against the local functions.

Usage::

    python benchmarks/bench_fanout.py [--workers 1 2] [--rows 24] [--omegas 80]
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import redis

from halfcar import TABLE1, fanout, periodicity_map
from halfcar.studies import P_VALUES, mass_centre_study

BIN = Path(sys.executable).parent


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_workers(n: int, url: str, tmp: Path) -> list[subprocess.Popen]:
    procs, logs = [], []
    # one core per worker process: the kernels single-threaded, so that workers, not threads, scale it
    env = dict(os.environ, HALFCAR_REDIS_URL=url, HALFCAR_CACHE_DIR=str(tmp / "cache"), NUMBA_NUM_THREADS="1",
               OMP_NUM_THREADS="1")
    for i in range(n):
        logs.append(tmp / f"worker{i}.log")
        procs.append(subprocess.Popen(
            [str(BIN / "celery"), "-A", "halfcar.fanout:worker_app", "worker", "--concurrency", "1",
             "--hostname", f"bench{i}@%h", "--loglevel", "INFO", "--without-gossip", "--without-mingle"],
            cwd=tmp, env=env, stdout=open(logs[-1], "w"), stderr=subprocess.STDOUT))
    deadline = time.monotonic() + 120
    while not all("ready" in log.read_text() for log in logs):
        if time.monotonic() > deadline:
            raise SystemExit("workers did not start")
        time.sleep(0.2)
    return procs


def stop(procs: list[subprocess.Popen]) -> None:
    for proc in procs:
        proc.send_signal(signal.SIGTERM)
    for proc in procs:
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--rows", type=int, default=24, help="amplitudes of the periodicity map")
    parser.add_argument("--omegas", type=int, default=80, help="frequencies of the periodicity map")
    args = parser.parse_args()

    omega = np.linspace(5.0, 100.0, args.omegas)
    y0 = np.linspace(0.01, 0.2, args.rows)
    print(f"periodicity map: {args.rows} amplitudes x {args.omegas} frequencies, settle 100, samples 32")
    print(f"design study: p over {len(P_VALUES)} values, 400-point sweeps (the paper's Fig. 15)")
    start = time.perf_counter()
    local_map = periodicity_map(TABLE1, omega, y0)
    t_map = time.perf_counter() - start
    start = time.perf_counter()
    mass_centre_study(TABLE1)
    t_study = time.perf_counter() - start
    print(f"  local (this process; the map on 2 threads, the study serial): map {t_map:.2f} s, "
          f"study {t_study:.2f} s")

    server = shutil.which("redis-server")
    if server is None:
        raise SystemExit("redis-server is required")
    port = free_port()
    url = f"redis://127.0.0.1:{port}/0"
    redis_proc = subprocess.Popen([server, "--port", str(port), "--bind", "127.0.0.1", "--save", "",
                                   "--appendonly", "no"], stdout=subprocess.DEVNULL)
    try:
        client = redis.Redis.from_url(url)
        for _ in range(100):
            try:
                client.ping()
                break
            except redis.ConnectionError:
                time.sleep(0.1)
        app = fanout.celery_app(url)
        for n in args.workers:
            with tempfile.TemporaryDirectory() as tmp:
                workers = start_workers(n, url, Path(tmp))
                try:
                    fanout.periodicity_map(TABLE1, omega[:3], y0[:n], settle=2, samples=4, app=app)  # warm
                    client.flushdb()
                    start = time.perf_counter()
                    remote = fanout.periodicity_map(TABLE1, omega, y0, app=app)
                    r_map = time.perf_counter() - start
                    assert np.array_equal(remote.period, local_map.period)
                    client.flushdb()
                    start = time.perf_counter()
                    fanout.parameter_study("p", TABLE1, P_VALUES, app=app)
                    r_study = time.perf_counter() - start
                    client.flushdb()
                    print(f"  {n} worker(s) x concurrency 1: map {r_map:.2f} s, study {r_study:.2f} s")
                finally:
                    stop(workers)
    finally:
        redis_proc.terminate()
        redis_proc.wait(timeout=20)


if __name__ == "__main__":
    main()
