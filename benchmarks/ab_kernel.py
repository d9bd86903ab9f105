"""A/B check of the solver kernels: this checkout against another (e.g. main), result by result.

Runs one fixed battery -- the window sweep (4 cars x 2 amplitudes, and a
steady start with unequal tracks), time responses, the steady-state sweep,
bifurcation diagrams, periodic orbits and ride drives -- once with each
checkout's ``halfcar`` (each in its own subprocess, each with a fresh numba
cache directory so that neither runs stale compiled code), and prints the
largest absolute deviation per group and every integer or shape mismatch.

Usage::

    python benchmarks/ab_kernel.py /work/main        # compare against the checkout at /work/main
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def battery(path: str) -> None:
    """Compute the battery with the halfcar importable here; pickle it to ``path``."""
    import halfcar
    from halfcar import Road, VehicleParams

    out: dict = {}

    def put(key, value):
        out[key] = np.asarray(value)

    cars = {
        "T1": halfcar.TABLE1,
        "p033": halfcar.TABLE1.with_ratio(0.33),
        "soft": VehicleParams(k=8000.0, c=600.0, kt=150000.0, m1=45.0, m2=60.0, kR=0.0),
        "undamped": VehicleParams(c=0.0),
    }
    grid = halfcar.frequency_grid(1.0, 100.0, 400)
    for name, car in cars.items():
        for y0 in (0.05, 0.1):
            r = halfcar.sweep(car, y0, omega=grid)
            put(f"window/{name}/{y0}/separation", r.separation)
            put(f"window/{name}/{y0}/airborne", r.airborne)
            put(f"window/{name}/{y0}/events", r.n_events)
            put(f"window/{name}/{y0}/steps", r.n_steps)
        r = halfcar.sweep(car, 0.1, 0.06, omega=grid[::4], initial="steady")
        put(f"window-steady-start/{name}/separation", r.separation)
        put(f"window-steady-start/{name}/events", r.n_events)
        for om in (8.0, 20.0, 55.0, 70.0, 90.0):
            resp = halfcar.simulate(car, Road.equal(0.1, om), 5.0, 2001)
            put(f"simulate/{name}/{om}/q", resp.q)
            put(f"simulate/{name}/{om}/q_dot", resp.q_dot)
            put(f"simulate/{name}/{om}/event_t", [e.t for e in resp.events])
            put(f"simulate/{name}/{om}/event_states", resp.event_states)
        resp = halfcar.simulate(car, Road(0.08, 0.12, 30.0, 0.7), 4.0, 1001)
        put(f"simulate-phase/{name}/q", resp.q)
        put(f"simulate-phase/{name}/event_t", [e.t for e in resp.events])
    for name in ("T1", "p033"):
        s = halfcar.sweep(cars[name], 0.1, omega=np.linspace(5.0, 100.0, 80), response="steady")
        put(f"steady/{name}/amplitude", s.amplitude)
        put(f"steady/{name}/period", s.period)
        put(f"steady/{name}/airborne", s.airborne)
        put(f"steady/{name}/multipliers", s.multipliers)
        put(f"steady/{name}/lyapunov", s.lyapunov)
        put(f"steady/{name}/jump", s.jump)
        put(f"steady/{name}/bifurcation_omega", [b.omega for b in s.bifurcations])
        out[f"steady/{name}/bifurcation_kind"] = [b.kind for b in s.bifurcations]
        put(f"steady/{name}/period_peaks", np.concatenate(s.period_peaks))
        d = halfcar.bifurcation_diagram(cars[name], 0.1, omega=np.linspace(20.0, 100.0, 33), settle=150,
                                        samples=32)
        put(f"bifurcation/{name}/samples", d.samples)
        put(f"bifurcation/{name}/period", d.period)
        put(f"bifurcation/{name}/lyapunov", d.lyapunov)
        put(f"bifurcation/{name}/period_peaks", d.period_peaks)
    for name, car in cars.items():
        for om in (10.0, 25.0, 60.0, 70.0, 85.0):
            o = halfcar.periodic_orbit(car, Road.equal(0.1, om))
            put(f"orbit/{name}/{om}/state", o.state)
            put(f"orbit/{name}/{om}/monodromy", o.monodromy)
            put(f"orbit/{name}/{om}/amplitude", o.amplitude)
            put(f"orbit/{name}/{om}/period", -1 if o.period is None else o.period)
            put(f"orbit/{name}/{om}/events", o.n_events)
    for name in ("T1", "soft"):
        for cls, speed in (("C", 80.0), ("D", 60.0)):
            resp = halfcar.drive(cars[name], halfcar.iso8608_profile(cls, 400.0, 0.05, seed=3), speed)
            put(f"drive/{name}/{cls}/q", resp.q)
            put(f"drive/{name}/{cls}/q_dot", resp.q_dot)
            put(f"drive/{name}/{cls}/event_t", [e.t for e in resp.events])
        resp = halfcar.drive(cars[name], halfcar.bump_profile(0.1, 1.0), 40.0, sample_rate=777.0)
        put(f"drive-bump/{name}/q", resp.q)
        put(f"drive-bump/{name}/event_t", [e.t for e in resp.events])
    with open(path, "wb") as f:
        pickle.dump(out, f)


def compare(a: dict, b: dict) -> float:
    worst: dict[str, tuple[float, str]] = {}
    bad = []
    for k in sorted(set(a) | set(b)):
        if k not in a or k not in b:
            bad.append(f"only on one side: {k}")
            continue
        x, y = a[k], b[k]
        if isinstance(x, list) or np.asarray(x).dtype.kind in "USO":
            if list(np.ravel(x)) != list(np.ravel(y)):
                bad.append(f"differs: {k}: {x} vs {y}")
            continue
        x, y = np.asarray(x), np.asarray(y)
        if x.shape != y.shape:
            bad.append(f"shape: {k}: {x.shape} vs {y.shape}")
            continue
        if x.dtype.kind in "iub":
            if not np.array_equal(x, y):
                bad.append(f"integers differ: {k}")
            continue
        fx, fy = np.isfinite(x), np.isfinite(y)
        if not np.array_equal(fx, fy):
            bad.append(f"non-finite pattern: {k}")
            continue
        d = float(np.max(np.abs(x[fx] - y[fy]))) if fx.any() else 0.0
        group = k.split("/")[0]
        if d >= worst.get(group, (-1.0, ""))[0]:
            worst[group] = (d, k)
    for group, (d, k) in sorted(worst.items()):
        print(f"{group:20s} max |deviation| {d:.3e}   ({k})")
    for line in bad:
        print("MISMATCH", line)
    overall = max(d for d, _ in worst.values())
    print(f"overall max |deviation| {overall:.3e}; {len(bad)} mismatches over {len(a)} results")
    return overall if not bad else float("inf")


def main() -> None:
    if len(sys.argv) == 3 and sys.argv[1] == "--battery":
        battery(sys.argv[2])
        return
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        sys.exit(__doc__)
    other = Path(sys.argv[1]).resolve()
    if not (other / "halfcar").is_dir():
        sys.exit(f"{other} is not a halfcar checkout (no halfcar/ in it)\n\n{__doc__}")
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for label, tree in (("reference", other), ("this checkout", ROOT)):
            out = os.path.join(tmp, f"{len(results)}.pkl")
            cache = os.path.join(tmp, f"cache{len(results)}")
            env = dict(os.environ, PYTHONPATH=str(tree), NUMBA_CACHE_DIR=cache)
            print(f"computing the battery with {label} ({tree}) ...", flush=True)
            script = str(Path(__file__).resolve())
            subprocess.run([sys.executable, script, "--battery", out], env=env, check=True, cwd=tmp)
            with open(out, "rb") as f:
                results.append(pickle.load(f))
    compare(*results)


if __name__ == "__main__":
    main()
