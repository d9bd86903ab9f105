"""The dashboard's calls into the analysis layer, all through the on-disk result cache.

Each function takes the params store (a plain dict) and returns a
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
from .state import road_of, vehicle_of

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


def time_response(store: dict[str, Any]) -> Computed[solver.TimeResponse]:
    """Time response of the store's vehicle on its road, from rest."""
    t_end = float(store["t_end"])
    samples = round(SAMPLES_PER_SECOND * t_end) + 1
    return _call(solver.simulate, vehicle_of(store), road_of(store), t_end=t_end, samples=samples)


def sweep(store: dict[str, Any]) -> Computed[analysis.SweepResult]:
    """Frequency response with and without separation on the default grid."""
    road = road_of(store)
    return _call(analysis.sweep, vehicle_of(store), road.y01, road.y02, omega_grid())


def linear(store: dict[str, Any]) -> Computed[analysis.LinearResponse]:
    """Linear transfer functions per metre of equal road on the default grid."""
    return _call(analysis.linear_response, vehicle_of(store), omega_grid(), 1.0, 1.0)


def resonances(store: dict[str, Any]) -> Computed[analysis.Resonances]:
    """Body resonances and their speeds on the paper's wavelengths."""
    return _call(analysis.resonances, vehicle_of(store), analysis.WAVELENGTHS)


def onset(store: dict[str, Any]) -> Computed[analysis.OnsetResult]:
    """Lift-off onset amplitude per wheel on the default grid."""
    return _call(analysis.liftoff_onset, vehicle_of(store), omega_grid())
