"""The dashboard's calls into the analysis layer, all through the on-disk result cache.

Each function takes validated parameter dataclasses and returns a
:class:`Computed` (result, wall time, cache hit), so a callback can become a
background callback later without change: the functions are pure, picklable
inputs in, immutable results out.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

import numpy as np

from .. import analysis, solver
from ..cache import ResultCache, default_cache
from ..params import Road, VehicleParams

T = TypeVar("T")

#: Sweep grid of the frequency-response views (the paper's range) [rad/s].
OMEGA_MIN, OMEGA_MAX, OMEGA_POINTS = 1.0, 100.0, 400
#: Output samples per simulated second of the time response (CSV resolution).
SAMPLES_PER_SECOND = 400

_cache: ResultCache | None = None


def get_cache() -> ResultCache:
    """The cache the dashboard uses (the process-wide default unless :func:`set_cache` was called)."""
    return _cache if _cache is not None else default_cache()


def set_cache(cache: ResultCache | None) -> None:
    """Use ``cache`` for every dashboard computation (None: back to the default)."""
    global _cache
    _cache = cache


@dataclass(frozen=True)
class Computed(Generic[T]):
    """A result with the wall time of obtaining it [s] and whether the cache had it."""

    result: T
    seconds: float
    hit: bool


def _call(func, *args: Any, **kwargs: Any) -> Computed:
    start = time.perf_counter()
    result, hit = get_cache().call(func, *args, **kwargs)
    return Computed(result, time.perf_counter() - start, hit)


def omega_grid() -> np.ndarray:
    """The frequency grid of the sweep and the linear views [rad/s]."""
    return analysis.frequency_grid(OMEGA_MIN, OMEGA_MAX, OMEGA_POINTS)


def time_response(vehicle: VehicleParams, road: Road, t_end: float) -> Computed[solver.TimeResponse]:
    """Time response from rest over ``[0, t_end]`` [s], ``SAMPLES_PER_SECOND`` samples per second."""
    samples = round(SAMPLES_PER_SECOND * float(t_end)) + 1
    return _call(solver.simulate, vehicle, road, t_end=float(t_end), samples=samples)


def sweep(vehicle: VehicleParams, y01: float, y02: float) -> Computed[analysis.SweepResult]:
    """Frequency response with and without separation on the default grid."""
    return _call(analysis.sweep, vehicle, float(y01), float(y02), omega_grid())


def linear(vehicle: VehicleParams) -> Computed[analysis.LinearResponse]:
    """Linear transfer functions per metre of equal road on the default grid."""
    return _call(analysis.linear_response, vehicle, omega_grid(), 1.0, 1.0)


def resonances(vehicle: VehicleParams) -> Computed[analysis.Resonances]:
    """Body resonances and their speeds on the paper's wavelengths."""
    return _call(analysis.resonances, vehicle, analysis.WAVELENGTHS)


def onset(vehicle: VehicleParams) -> Computed[analysis.OnsetResult]:
    """Lift-off onset amplitude per wheel on the default grid."""
    return _call(analysis.liftoff_onset, vehicle, omega_grid())
