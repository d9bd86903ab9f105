"""Compile every kernel, or load it from numba's on-disk cache, before anyone waits for it.

Each compiled entry point -- the time-stepping loop on a harmonic and on a
piecewise-linear road, the parallel and serial sweeps, the compiled Newton --
is called once on a tiny problem.  Run at install or image build time
(``python -m halfcar warmup``) so that the cache is filled, and in every
server worker before it accepts requests.
"""

from __future__ import annotations

import numpy as np

from .analysis import bifurcation_diagram, periodic_orbit, rest_onset, steady_sweep
from .drive import drive
from .params import Road, VehicleParams
from .roads import bump_profile
from .solver import simulate, steady_peaks

__all__ = ["warm_up"]


def warm_up() -> None:
    """Run every compiled kernel once on a tiny problem (a few hundred milliseconds once cached)."""
    vehicle = VehicleParams()
    simulate(vehicle, Road.equal(0.1, 20.0), 0.5, 3)
    omegas = np.array([20.0, 70.0])
    steady_peaks(vehicle, 0.1, 0.1, omegas, np.array([0.5, 0.5]))
    steady_peaks(vehicle, 0.1, 0.1, omegas, np.array([0.5, 0.5]), serial=True)  # for forked workers
    rest_onset(vehicle, omegas)
    periodic_orbit(vehicle, Road.equal(0.1, 20.0), period=1)
    steady_sweep(vehicle, 0.1, omega=np.array([20.0, 21.0]), settle=2, samples=4)
    bifurcation_diagram(vehicle, 0.1, omega=omegas, settle=2, samples=4, direction="up")
    drive(vehicle, bump_profile(0.5, 0.05, dx=0.05, lead_in=0.1, lead_out=0.2), 30.0)
