"""Benchmark: the steady-state analysis -- steady sweep, bifurcation diagram, single orbits (warm).

Targets (Table 1, y0 = 0.1 m, this 2-core machine):

* steady-state 400-point frequency response with stability: <= 150 ms;
* bifurcation diagram, 400 omega x (200 settle + 64 sample periods), both
  directions: <= 2 s, first progress report within 300 ms;
* a single ``periodic`` solve: <= 5 ms.

Every figure is a median over repeats within one run, printed with min and
max; the machine is shared, so compare numbers from the same run.

Usage::

    python benchmarks/bench_orbits.py [--repeats 7]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

import halfcar


def _timed(func, repeats: int) -> list[float]:
    out = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        out.append(time.perf_counter() - start)
    return out


def _line(name: str, times: list[float], unit: str = "ms", target: float | None = None) -> None:
    scale = 1e3 if unit == "ms" else 1.0
    med = statistics.median(times) * scale
    verdict = ""
    if target is not None:
        verdict = f"  (target <= {target:g} {unit}: {'met' if med <= target else 'MISSED'})"
    print(f"{name}: median {med:.1f} {unit}, min {min(times) * scale:.1f}, max {max(times) * scale:.1f} "
          f"over {len(times)} runs{verdict}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    car, y0 = halfcar.TABLE1, 0.1
    grid = np.linspace(1.0, 100.0, 400)
    # warm: load the kernels from numba's cache
    halfcar.steady_sweep(car, y0, omega=grid[::40])
    halfcar.bifurcation_diagram(car, y0, omega=grid[::80], settle=4, samples=8)
    halfcar.periodic_orbit(car, halfcar.Road.equal(y0, 20.0))

    steady = halfcar.steady_sweep(car, y0, omega=grid)
    print(f"steady sweep: {np.count_nonzero(steady.period == 0)} of 400 frequencies non-periodic, "
          f"{len(steady.bifurcations)} located bifurcations, {steady.branch.omega.size} branch points")
    _line("steady-state sweep, 400 points, with stability",
          _timed(lambda: halfcar.steady_sweep(car, y0, omega=grid), args.repeats), target=150)

    window = _timed(lambda: halfcar.sweep(car, y0, omega=grid), args.repeats)
    _line("for comparison: the paper's window sweep, 400 points", window)

    first = []

    def bifurcation() -> None:
        start = time.perf_counter()
        seen = []

        def progress(done, total):
            if not seen:
                seen.append(time.perf_counter() - start)

        halfcar.bifurcation_diagram(car, y0, omega=grid, settle=200, samples=64, progress=progress)
        first.append(seen[0])

    reps = max(3, args.repeats // 2)
    _line("bifurcation diagram, 400 x (200 + 64) periods, up and down", _timed(bifurcation, reps),
          unit="s", target=2.0)
    _line("  first progress report", first, target=300)

    road = halfcar.Road.equal(y0, 45.0)
    guess = halfcar.periodic_orbit(car, road).state + 1e-4
    _line("periodic orbit, period given (2, omega = 45), Newton from a nearby state",
          _timed(lambda: halfcar.periodic_orbit(car, road, 2, initial=guess), 20 * args.repeats), target=5)
    _line("periodic orbit, period found (omega = 45: settle 200 periods, search 1..16)",
          _timed(lambda: halfcar.periodic_orbit(car, road), 20 * args.repeats), target=5)


if __name__ == "__main__":
    main()
