"""Compile every kernel, or load it from numba's on-disk cache, before anyone waits for it.

Each compiled entry point -- the time-stepping loop on a harmonic and on a
piecewise-linear road, the sweep over frequency, the compiled Newton -- is
called once on a tiny problem.  Run at install or image build time
(``python -m halfcar warmup``) so that the cache is filled, and in every
server worker before it accepts requests.

The kernels fall in two groups that share no large compile: the runs (the
general build of the time-stepping loop, which a single run, the shooting
Newton and a drive over a profile link) and the sweeps (the loop built
again for harmonic roads without recording or tangents, 12 % faster).  On
a fresh install ``warm_up(processes=2)`` compiles the two groups in two
processes at once, then loads both here.
"""

from __future__ import annotations

import multiprocessing

import numpy as np

from ._kernels._compile import PARALLEL_COMPILE
from .analysis import bifurcation_diagram, periodic_orbit, rest_onset, steady_sweep
from .drive import drive
from .params import Road, VehicleParams
from .roads import bump_profile
from .solver import simulate, steady_peaks

__all__ = ["GROUPS", "warm_up"]

_OMEGAS = np.array([20.0, 70.0])


def _runs() -> None:
    vehicle = VehicleParams()
    simulate(vehicle, Road.equal(0.1, 20.0), 0.5, 3)
    periodic_orbit(vehicle, Road.equal(0.1, 20.0), period=1)
    steady_sweep(vehicle, 0.1, omega=np.array([20.0, 21.0]), settle=2, samples=4)
    bifurcation_diagram(vehicle, 0.1, omega=_OMEGAS, settle=2, samples=4, direction="up")
    drive(vehicle, bump_profile(0.5, 0.05, dx=0.05, lead_in=0.1, lead_out=0.2), 30.0)


def _sweeps() -> None:
    vehicle = VehicleParams()
    steady_peaks(vehicle, 0.1, 0.1, _OMEGAS, np.array([0.5, 0.5]))
    rest_onset(vehicle, _OMEGAS)


#: The kernel groups, each warmed by calling it: no two share a large compile.
GROUPS = {"runs": _runs, "sweeps": _sweeps}


def _warm_group(name: str) -> None:
    GROUPS[name]()


def warm_up(processes: int = 1) -> None:
    """Run every compiled kernel once on a tiny problem (a few hundred milliseconds once cached).

    With ``processes`` > 1 (and a POSIX system: the cache index is locked
    across processes) the groups first compile in that many fresh processes
    at once; this process then loads them from the disk cache, compiling
    here only what it does not find.
    """
    if processes > 1 and PARALLEL_COMPILE:
        with multiprocessing.get_context("spawn").Pool(min(processes, len(GROUPS))) as pool:
            pool.map(_warm_group, list(GROUPS))
    for group in GROUPS.values():
        group()
