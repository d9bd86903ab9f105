"""Benchmark: ride and road holding on a random road (warm), against solve_ivp on the same road.

Target (Table 1, ISO 8608 class C, 1 km at 80 km/h, dx = 0.05 m: 45 s of
driving, 20,000 road samples, identical tracks): ``ride`` -- the exact drive
plus the metrics -- <= 50 ms warm on this machine.

The comparison is the tests' oracle on the same piecewise-linear road:
``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-12), restarted at every road
sample (where the road's slope jumps) and at every lift-off and touch-down
its event location finds, steps capped at 1/64 of the wheel-hop period (a
larger cap steps over the shortest hops: with steps of one road sample,
2.25 ms here, it missed most of the 264 events).  Its time, its event count
and its largest deviation from our exact answer are printed.  Medians over
repeats within one run; the machine is shared, so compare numbers from the
same run.

Usage::

    python benchmarks/bench_ride.py [--repeats 7] [--road-class C] [--speed 80] [--no-oracle]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import numpy as np
from reference import reference_road

import halfcar
from halfcar.analysis.ride import ride_metrics


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--road-class", default="C")
    parser.add_argument("--speed", type=float, default=80.0, help="[km/h]")
    parser.add_argument("--no-oracle", action="store_true", help="skip the solve_ivp comparison (~30 s)")
    args = parser.parse_args()
    car = halfcar.TABLE1
    profile = halfcar.iso8608_profile(args.road_class, 1000.0, 0.05, seed=1)
    ride_metrics(halfcar.drive(car, profile, args.speed))  # warm: load the kernels

    drives, metrics, totals = [], [], []
    for _ in range(args.repeats):
        start = time.perf_counter()
        resp = halfcar.drive(car, profile, args.speed)
        mid = time.perf_counter()
        out = ride_metrics(resp)
        end = time.perf_counter()
        drives.append(mid - start)
        metrics.append(end - mid)
        totals.append(end - start)
    med = statistics.median(totals) * 1e3
    print(f"class {args.road_class}, 1 km at {args.speed:g} km/h, {profile.distance.size} samples, "
          f"{resp.t[-1]:.1f} s driven, {len(resp.events)} lift-off/touch-down events")
    print(f"drive: median {statistics.median(drives) * 1e3:.1f} ms; metrics: median "
          f"{statistics.median(metrics) * 1e3:.1f} ms")
    print(f"ride (drive + metrics): median {med:.1f} ms, min {min(totals) * 1e3:.1f}, "
          f"max {max(totals) * 1e3:.1f} over {args.repeats} runs  (target <= 50 ms: "
          f"{'met' if med <= 50 else 'MISSED'})")
    print(f"  DLC {out.dlc}, weighted body rms {out.weighted_rms_body_acc:.4f} m/s^2")
    if args.no_oracle:
        return
    t_knots = profile.distance / (args.speed / 3.6)
    start = time.perf_counter()
    ref = reference_road(car, t_knots, profile.left, profile.right, float(resp.t[-1]), 0, t_eval=resp.t)
    scipy_s = time.perf_counter() - start
    dev = float(np.abs(ref.y[:, :4] - resp.q).max())
    print(f"solve_ivp oracle on the same road: {scipy_s:.1f} s ({scipy_s * 1e3 / med:.0f}x the exact ride), "
          f"{len(ref.events)} events; largest deviation from the exact response {dev:.1e} m/rad")


if __name__ == "__main__":
    main()
