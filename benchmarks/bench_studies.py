"""Benchmark: the design studies of Figs. 12-15 (warm, median of repeats).

Target (issue 5): the mass-centre study at 21 values of p x 400 frequencies
in <= 2 s on this 2-core machine.

Usage::

    python benchmarks/bench_studies.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import halfcar
from halfcar.studies import amplitude_study, anti_roll_study, mass_centre_study


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    car = halfcar.TABLE1
    halfcar.sweep(car, 0.1, omega=[10.0, 20.0])  # load the kernels
    for name, run in [
        ("mass-centre study, 21 p x 400 omega", lambda: mass_centre_study(car)),
        ("anti-roll study, 2 kR x 400 omega", lambda: anti_roll_study(car)),
        ("amplitude study, 3 y0 x 400 omega", lambda: amplitude_study(car)),
    ]:
        times = [run().compute_seconds for _ in range(args.repeats)]
        print(
            f"{name}: median {statistics.median(times):.2f} s, "
            f"min {min(times):.2f} s, max {max(times):.2f} s over {args.repeats} runs"
        )


if __name__ == "__main__":
    main()
