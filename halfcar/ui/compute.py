"""The dashboard's calls into the analysis layer, all through the on-disk result cache.

Each function takes validated parameter dataclasses and returns a
:class:`Computed` (result, wall time, cache hit), so a callback can become a
background callback later without change: the functions are pure, picklable
inputs in, immutable results out.

The bifurcation diagram is the one long computation (a background job): it
reports progress and can be cancelled, and the views can ask whether the
cache has it without computing it (:func:`cached_bifurcation`).  Its grid
and run lengths are module settings (:data:`BIF_POINTS`, :data:`BIF_SETTLE`,
:data:`BIF_SAMPLES`), so tests can use a small one; every one of them is
part of the cache key.
"""

from __future__ import annotations

import contextvars
import time
from collections.abc import Callable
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
#: Grid of the bifurcation diagram [rad/s] and the road periods settled / sampled at each frequency.
BIF_OMEGA_MIN, BIF_OMEGA_MAX, BIF_POINTS = 1.0, 100.0, 400
BIF_SETTLE, BIF_SAMPLES = 200, 64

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


def _call(func, *args: Any, cache: ResultCache | None = None, **kwargs: Any) -> Computed:
    start = time.perf_counter()
    result, hit = (cache or get_cache()).call(func, *args, **kwargs)
    return Computed(result, time.perf_counter() - start, hit)


def omega_grid() -> np.ndarray:
    """The frequency grid of the sweep and the linear views [rad/s]."""
    return analysis.frequency_grid(OMEGA_MIN, OMEGA_MAX, OMEGA_POINTS)


def time_response(
    vehicle: VehicleParams, road: Road, t_end: float, start: str = "rest"
) -> Computed[solver.TimeResponse]:
    """Time response over ``[0, t_end]`` [s], ``SAMPLES_PER_SECOND`` samples per second.

    ``start`` "rest": from static equilibrium at rest (the paper); "steady":
    from the state of :func:`start_orbit` (the converged periodic orbit, or
    the settled motion where none is found).
    """
    samples = round(SAMPLES_PER_SECOND * float(t_end)) + 1
    if start == "rest":
        return _call(solver.simulate, vehicle, road, t_end=float(t_end), samples=samples)
    if start != "steady":
        raise ValueError(f"`start` must be 'rest' or 'steady', got {start!r}")
    orbit = start_orbit(vehicle, road)
    run = _call(solver.simulate, vehicle, road, t_end=float(t_end), samples=samples,
                initial=np.asarray(orbit.result.state, dtype=float))
    return Computed(run.result, orbit.seconds + run.seconds, orbit.hit and run.hit)


def start_orbit(vehicle: VehicleParams, road: Road) -> Computed[analysis.PeriodicOrbit]:
    """The steady state a "steady" run starts on: :func:`halfcar.periodic_orbit` with its period found.

    Its ``state`` is the orbit at t = 0 (road phase 0) or, when no stable
    periodic orbit is found (``period`` None), the motion after the search's
    settling periods.
    """
    return _call(analysis.periodic_orbit, vehicle, road)


def sweep(vehicle: VehicleParams, y01: float, y02: float) -> Computed[analysis.SweepResult]:
    """Frequency response with and without separation on the default grid."""
    return _call(analysis.sweep, vehicle, float(y01), float(y02), omega_grid())


def separation_point(vehicle: VehicleParams, y01: float, y02: float) -> Computed[float | None]:
    """The window sweep's separation point S on the default grid, without the sweep (closed form)."""
    return _call(analysis.separation_point, vehicle, float(y01), float(y02), omega_grid())


def linear(vehicle: VehicleParams) -> Computed[analysis.LinearResponse]:
    """Linear transfer functions per metre of equal road on the default grid."""
    return _call(analysis.linear_response, vehicle, omega_grid(), 1.0, 1.0)


def resonances(vehicle: VehicleParams) -> Computed[analysis.Resonances]:
    """Body resonances and their speeds on the paper's wavelengths."""
    return _call(analysis.resonances, vehicle, analysis.WAVELENGTHS)


def onset(vehicle: VehicleParams) -> Computed[analysis.OnsetResult]:
    """Lift-off onset amplitude per wheel on the default grid."""
    return _call(analysis.liftoff_onset, vehicle, omega_grid())


def orbit_run(vehicle: VehicleParams, road: Road, samples_per_period: int = 200
              ) -> Computed[solver.TimeResponse] | None:
    """One period of the :func:`start_orbit` orbit, finely sampled (None where no orbit was found)."""
    orbit = start_orbit(vehicle, road).result
    if orbit.period is None:
        return None
    n = int(orbit.period)
    return _call(solver.simulate, vehicle, road, t_end=n * 2.0 * np.pi / road.omega,
                 samples=n * samples_per_period + 1, initial=np.asarray(orbit.state, dtype=float))


def steady_sweep(vehicle: VehicleParams, y01: float, y02: float) -> Computed[analysis.SteadySweep]:
    """The steady-state frequency response (orbits, stability, bifurcations) on the default grid."""
    return _call(analysis.steady_sweep, vehicle, float(y01), float(y02), omega_grid())


def rest_onset(vehicle: VehicleParams) -> Computed[analysis.RestOnset]:
    """First lift-off from rest: the smallest equal road amplitude per frequency, on the default grid."""
    return _call(analysis.rest_onset, vehicle, omega_grid())


# --- the bifurcation diagram: progress, cancel, and a look into the cache -----------------------------

Progress = Callable[[int, int], Any]


class Cancelled(Exception):
    """The bifurcation diagram was cancelled through its progress callback (nothing is cached)."""


class _NotCached(Exception):
    """Raised inside the cache call when only a look into the cache was asked for."""


_progress: contextvars.ContextVar[Progress | None] = contextvars.ContextVar("bif_progress", default=None)
_peek: contextvars.ContextVar[bool] = contextvars.ContextVar("bif_peek", default=False)


def _diagram(vehicle: VehicleParams, y01: float, y02: float, omega: np.ndarray, settle: int,
             samples: int) -> analysis.BifurcationDiagram:
    """The cached function: its arguments are the key; the progress callback is passed beside them."""
    if _peek.get():
        raise _NotCached
    out = analysis.bifurcation_diagram(vehicle, y01, y02, omega, settle=settle, samples=samples,
                                       direction="both", progress=_progress.get())
    if out is None:
        raise Cancelled
    return out


def bifurcation_grid() -> np.ndarray:
    """The frequency grid of the bifurcation diagram [rad/s]."""
    return analysis.frequency_grid(BIF_OMEGA_MIN, BIF_OMEGA_MAX, BIF_POINTS)


def _bif_args(vehicle: VehicleParams, y01: float, y02: float) -> tuple:
    return vehicle, float(y01), float(y02), bifurcation_grid(), int(BIF_SETTLE), int(BIF_SAMPLES)


def bifurcation(
    vehicle: VehicleParams,
    y01: float,
    y02: float,
    progress: Progress | None = None,
    cache: ResultCache | None = None,
) -> Computed[analysis.BifurcationDiagram]:
    """Bifurcation diagram (up and down sweeps) on :func:`bifurcation_grid`, through the cache.

    Parameters
    ----------
    vehicle : VehicleParams
    y01, y02 : float
        road amplitudes [m].
    progress : callable(done, total), optional
        called after every frequency of either sweep; returning False cancels.
    cache : ResultCache, optional
        default :func:`get_cache` (a background worker passes its own).

    Raises
    ------
    Cancelled
        when ``progress`` returned False.
    """
    token = _progress.set(progress)
    try:
        return _call(_diagram, *_bif_args(vehicle, y01, y02), cache=cache)
    finally:
        _progress.reset(token)


def cached_bifurcation(vehicle: VehicleParams, y01: float, y02: float,
                       cache: ResultCache | None = None) -> Computed[analysis.BifurcationDiagram] | None:
    """The bifurcation diagram if the cache has it (never computed here), else None."""
    token = _peek.set(True)
    try:
        return _call(_diagram, *_bif_args(vehicle, y01, y02), cache=cache)
    except _NotCached:
        return None
    finally:
        _peek.reset(token)
