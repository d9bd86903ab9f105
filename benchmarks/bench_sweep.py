"""Benchmark: the 400-point sweep and one time response, against the paper's method.

Measures, in one run on this machine:

* the 400-point nonlinear sweep (omega = 1..100 rad/s, Table 1, y0 = 0.1 m),
  warm, median of repeats -- ``SweepResult.compute_seconds``;
* a single 5 s time response (2001 samples) at y0 = 0.1 m, omega = 20 rad/s, warm;
* the paper's method: scipy's RK45 at default tolerances with the contact
  indicator switching *inside* the right-hand side (as MATLAB ode45 was used),
  on a sample of the same frequencies, scaled to 400;
* the accuracy of both against a reference: DOP853 at rtol 1e-12 with terminal
  events, a restart per contact mode, max_step 1 ms, and the window peak
  polished on its dense output.

Usage::

    python benchmarks/bench_sweep.py            # every 20th frequency for the slow methods
    python benchmarks/bench_sweep.py --stride 40 --repeats 31
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import scipy.optimize
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from reference import rhs_factory  # noqa: E402

import halfcar  # noqa: E402

Y0 = 0.1
VEHICLE = halfcar.TABLE1


def paper_method_peaks(omega: float, t_end: float) -> np.ndarray:
    """RK45 at default tolerances, switching by the indicator inside the RHS."""
    rhs_by_mode = {
        a: rhs_factory(VEHICLE, Y0, Y0, omega, a)[0]
        for a in [(False, False), (True, False), (False, True), (True, True)]
    }
    x_T = VEHICLE.static_compressions

    def rhs(t, s):
        road = Y0 * np.sin(omega * t)
        airborne = (s[2] - road >= x_T[0], s[3] - road >= x_T[1])  # eqs. 8, 10
        return rhs_by_mode[airborne](t, s)

    # like ode45's output: the solver's own steps, refined 4x
    sol = solve_ivp(rhs, (0.0, t_end), np.zeros(8), method="RK45", dense_output=True)
    t = np.linspace(t_end / 2, t_end, max(4 * len(sol.t), 2000))
    return np.abs(sol.sol(t)[:4]).max(axis=1)


def reference_peaks(omega: float, t_end: float) -> np.ndarray:
    """Tight, event-switched DOP853; window peaks polished on the dense output."""
    airborne = [False, False]
    state, t0 = np.zeros(8), 0.0
    peaks = np.zeros(4)
    while True:
        rhs, x_T = rhs_factory(VEHICLE, Y0, Y0, omega, tuple(airborne))
        events = []
        for i in range(2):

            def ev(t, s, i=i, x_T=x_T):
                return s[2 + i] - Y0 * np.sin(omega * t) - x_T[i]

            ev.terminal = True
            ev.direction = -1.0 if airborne[i] else 1.0
            events.append(ev)
        sol = solve_ivp(
            rhs,
            (t0, t_end),
            state,
            method="DOP853",
            rtol=1e-12,
            atol=1e-14,
            max_step=1e-3,
            dense_output=True,
            events=events,
        )
        lo, hi = max(t0, t_end / 2), sol.t[-1]
        if hi > lo:
            t = np.linspace(lo, hi, max(int((hi - lo) / 2e-4), 3))
            y = np.abs(sol.sol(t)[:4])
            for j in range(4):
                # polish every sampled local maximum near the top, not only the
                # largest sample: the true peak can hide next to a lower sample
                yj = y[j]
                near_top = np.flatnonzero(yj >= yj.max() * (1 - 1e-3))
                peaks[j] = max(peaks[j], yj.max())
                for k in near_top:
                    if 0 < k < len(t) - 1 and not (yj[k] >= yj[k - 1] and yj[k] >= yj[k + 1]):
                        continue
                    a, b = t[max(k - 1, 0)], t[min(k + 1, len(t) - 1)]
                    res = scipy.optimize.minimize_scalar(
                        lambda s, j=j, f=sol.sol: -abs(f(s)[j]),
                        bounds=(a, b),
                        method="bounded",
                        options={"xatol": 1e-12},
                    )
                    peaks[j] = max(peaks[j], -res.fun)
        if sol.status != 1:
            return peaks
        te, wheel = min((sol.t_events[i][0], i) for i in range(2) if len(sol.t_events[i]))
        state, t0 = sol.y_events[wheel][0], te
        airborne[wheel] = not airborne[wheel]


def relative_error(values: np.ndarray, ref: np.ndarray) -> np.ndarray:
    return np.abs(values - ref) / np.abs(ref)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=21, help="timed repeats of the fast calls")
    parser.add_argument("--stride", type=int, default=20, help="every Nth frequency for the slow methods")
    args = parser.parse_args()

    grid = halfcar.frequency_grid(1.0, 100.0, 400)
    halfcar.sweep(VEHICLE, Y0, omega=grid)  # compile / load the kernels
    sweep_times = [halfcar.sweep(VEHICLE, Y0, omega=grid).compute_seconds for _ in range(args.repeats)]
    ours = halfcar.sweep(VEHICLE, Y0, omega=grid)

    road = halfcar.Road.equal(Y0, 20.0)
    halfcar.simulate(VEHICLE, road, 5.0, 2001)
    sim_times = []
    for _ in range(args.repeats * 5):
        start = time.perf_counter()
        halfcar.simulate(VEHICLE, road, 5.0, 2001)
        sim_times.append(time.perf_counter() - start)

    sample = np.arange(0, len(grid), args.stride)
    paper_times, paper_err, our_err = [], [], []
    for i in sample:
        omega, t_end = float(grid[i]), float(ours.t_end[i])
        start = time.perf_counter()
        paper = paper_method_peaks(omega, t_end)
        paper_times.append(time.perf_counter() - start)
        ref = reference_peaks(omega, t_end)
        paper_err.append(relative_error(paper, ref))
        our_err.append(relative_error(ours.separation[i], ref))
        print(
            f"  omega {omega:7.3f} rad/s: paper-method {paper_times[-1] * 1e3:8.1f} ms, "
            f"max rel err ours {our_err[-1].max():.1e}, paper method {paper_err[-1].max():.1e}",
            flush=True,
        )
    paper_err = np.array(paper_err)
    our_err = np.array(our_err)
    sweep_median = statistics.median(sweep_times)
    paper_400 = sum(paper_times) * len(grid) / len(sample)

    print()
    print(f"halfcar {halfcar.__version__}, numba threads {halfcar.solver.numba.get_num_threads()}")
    print(
        f"400-point sweep (warm): median {sweep_median * 1e3:.1f} ms, min {min(sweep_times) * 1e3:.1f} ms, "
        f"max {max(sweep_times) * 1e3:.1f} ms over {args.repeats} runs "
        f"({int(ours.n_steps.sum())} steps, {int(ours.n_events.sum())} events)"
    )
    print(
        f"5 s time response (warm): median {statistics.median(sim_times) * 1e3:.2f} ms, "
        f"max {max(sim_times) * 1e3:.2f} ms over {len(sim_times)} runs"
    )
    print(
        f"paper's method on {len(sample)} of the frequencies: {sum(paper_times):.2f} s, "
        f"scaled to 400: {paper_400:.1f} s"
    )
    print(f"speed-up: {paper_400 / sweep_median:.0f}x")
    print(f"accuracy vs reference (relative, over {len(sample)} frequencies x 4 coordinates):")
    print(f"  ours:   median {np.median(our_err):.1e}, max {our_err.max():.1e}")
    print(f"  paper:  median {np.median(paper_err):.1e}, max {paper_err.max():.1e}")
    print(
        f"  ratio of medians {np.median(paper_err) / np.median(our_err):.0f}x, "
        f"ratio of maxima {paper_err.max() / our_err.max():.0f}x"
    )


if __name__ == "__main__":
    main()
