"""Time the 400-point window sweep (as bench_sweep.py does) or the steady sweep, for two checkouts in one run.

Each measurement is a fresh subprocess with the checkout on PYTHONPATH and
NUMBA_NUM_THREADS set (1: one core; 2: both), which warms the kernels and
reports the median of ``--repeats`` ``SweepResult.compute_seconds`` (Table 1,
y0 = 0.1 m, omega = 1..100 rad/s, 400 points).  Rounds alternate the two
checkouts so that both see the same machine load.

Usage::

    python benchmarks/ab_sweep_time.py /work/main [--rounds 3] [--repeats 21] [--what steady]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHILD = {
    "window": """
import statistics, numba, halfcar
grid = halfcar.frequency_grid(1.0, 100.0, 400)
halfcar.sweep(halfcar.TABLE1, 0.1, omega=grid)
t = [halfcar.sweep(halfcar.TABLE1, 0.1, omega=grid).compute_seconds for _ in range({repeats})]
print(statistics.median(t) * 1e3, numba.get_num_threads())
""",
    "steady": """
import statistics, time, numba, halfcar
grid = halfcar.frequency_grid(1.0, 100.0, 400)
halfcar.steady_sweep(halfcar.TABLE1, 0.1, omega=grid)
t = []
for _ in range({repeats}):
    start = time.perf_counter()
    halfcar.steady_sweep(halfcar.TABLE1, 0.1, omega=grid)
    t.append(time.perf_counter() - start)
print(statistics.median(t) * 1e3, numba.get_num_threads())
""",
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("other", help="the other checkout (e.g. /work/main)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=21)
    parser.add_argument("--what", choices=sorted(CHILD), default="window",
                        help="the window sweep (default) or the steady-state sweep (Table 1, y0 = 0.1 m)")
    args = parser.parse_args()
    trees = {"other": Path(args.other).resolve(), "this": ROOT}
    results: dict = {(k, th): [] for k in trees for th in (1, 2)}
    for rnd in range(args.rounds):
        for th in (1, 2):
            for key, tree in trees.items():
                env = dict(os.environ, PYTHONPATH=str(tree), NUMBA_NUM_THREADS=str(th))
                child = CHILD[args.what].format(repeats=args.repeats)
                out = subprocess.run([sys.executable, "-c", child], env=env, capture_output=True, text=True,
                                     check=True, cwd="/").stdout.split()
                results[key, th].append(float(out[0]))
                load = open("/proc/loadavg").read().split()[0]
                print(f"round {rnd + 1} {key:5s} threads {th}: median {float(out[0]):6.1f} ms (load {load})",
                      flush=True)
    for th in (1, 2):
        o = statistics.median(results["other", th])
        t = statistics.median(results["this", th])
        print(f"threads {th}: other {o:.1f} ms, this {t:.1f} ms (median of {args.rounds} round medians), "
              f"ratio {o / t:.2f}x")


if __name__ == "__main__":
    main()
