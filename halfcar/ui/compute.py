"""The dashboard's calls into the analysis layer, all through the on-disk result cache.

Each function takes validated parameter dataclasses and returns a
:class:`Computed` (result, wall time, cache hit), so a callback can become a
background callback later without change: the functions are pure, picklable
inputs in, immutable results out.

The bifurcation diagram is a long computation (a background job): it
reports progress and can be cancelled, and the views can ask whether the
cache has it without computing it (:func:`cached_bifurcation`).  Its grid
and run lengths are module settings (:data:`BIF_POINTS`, :data:`BIF_SETTLE`,
:data:`BIF_SAMPLES`), so tests can use a small one; every one of them is
part of the cache key.

The steady-state frequency response (:func:`steady_sweep`, ~0.65 s for a new
car) is drawn in two steps: the frequency view first draws what the cache
has and what is cheap -- the linear response to the road (:func:`linear_road`,
closed form) and the separation point S (:func:`separation_point`) -- and
asks whether the cache has the rest without computing it
(:func:`cached_steady_sweep`, :func:`cached_sweep`,
:func:`cached_separation_point`); a second request computes it.

The (omega, y0) periodicity map is the other background job: one cache entry
per amplitude row (:func:`periodicity_map`; :func:`cached_periodicity_map` reads it whole,
:func:`cached_map_rows` the rows finished so far), on a grid chosen by name (:data:`PMAP_SIZES`).
"""

from __future__ import annotations

import contextvars
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

import numpy as np

from .. import analysis, solver
from ..analysis.ride import RideReport, ride_report
from ..cache import ResultCache, default_cache, shared_url
from ..drive import drive
from ..flow import single_threaded_blas
from ..params import Road, VehicleParams
from ..roads import RoadProfile
from .roads import RideRoad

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


def _lookup(func, *args: Any, **kwargs: Any) -> Computed | None:
    """``func(*args, **kwargs)`` if the cache has it (never computed here), else None."""
    start = time.perf_counter()
    result, hit = get_cache().lookup(func, *args, **kwargs)
    return Computed(result, time.perf_counter() - start, True) if hit else None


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


def _phase(phase: float) -> dict[str, float]:
    """``phase`` as an analysis keyword: none for the in-phase road (its cache keys stay as they were)."""
    return {"phase": float(phase)} if phase else {}


def sweep(vehicle: VehicleParams, y01: float, y02: float,
          phase: float = 0.0) -> Computed[analysis.SweepResult]:
    """Frequency response with and without separation on the default grid.

    ``phase``: how far the right road lags the left one [rad].
    """
    return _call(analysis.sweep, vehicle, float(y01), float(y02), omega_grid(), **_phase(phase))


def separation_point(vehicle: VehicleParams, y01: float, y02: float,
                     phase: float = 0.0) -> Computed[float | None]:
    """The window sweep's separation point S on the default grid [rad/s].

    On the in-phase road without the sweep (closed form,
    :func:`halfcar.analysis.separation_point`); with a left-right ``phase`` lag [rad]
    from the window sweep itself (the closed form is written for the in-phase road).
    """
    if phase:
        got = sweep(vehicle, y01, y02, phase)
        return Computed(got.result.separation_omega, got.seconds, got.hit)
    return _call(analysis.separation_point, vehicle, float(y01), float(y02), omega_grid())


def cached_sweep(vehicle: VehicleParams, y01: float, y02: float,
                 phase: float = 0.0) -> Computed[analysis.SweepResult] | None:
    """:func:`sweep` if the cache has it (never computed here), else None."""
    return _lookup(analysis.sweep, vehicle, float(y01), float(y02), omega_grid(), **_phase(phase))


def cached_separation_point(vehicle: VehicleParams, y01: float, y02: float,
                            phase: float = 0.0) -> Computed[float | None] | None:
    """:func:`separation_point` where it needs no sweep, else None.

    On the in-phase road it is the closed form (computed here if need be: a
    few milliseconds); with a ``phase`` lag it is the window sweep's, given
    only if the cache has that sweep.
    """
    if phase:
        got = cached_sweep(vehicle, y01, y02, phase)
        return None if got is None else Computed(got.result.separation_omega, got.seconds, True)
    return separation_point(vehicle, y01, y02)


def linear_road(vehicle: VehicleParams, y01: float, y02: float,
                phase: float = 0.0) -> Computed[analysis.LinearResponse]:
    """The linear steady state (wheels on the road) on this road, on the default grid.

    Closed form (:func:`halfcar.analysis.linear_response`), the same curve as
    the :func:`steady_sweep`'s ``linear`` (its amplitudes).
    """
    return _call(analysis.linear_response, vehicle, omega_grid(), float(y01), float(y02), float(phase))


def linear(vehicle: VehicleParams) -> Computed[analysis.LinearResponse]:
    """Linear transfer functions per metre of equal road on the default grid."""
    return _call(analysis.linear_response, vehicle, omega_grid(), 1.0, 1.0)


def resonances(vehicle: VehicleParams) -> Computed[analysis.Resonances]:
    """Body resonances and their speeds on the paper's wavelengths."""
    return _call(analysis.resonances, vehicle, analysis.WAVELENGTHS)


def speed_curve(vehicle: VehicleParams) -> Computed[analysis.LinearResponse]:
    """:func:`linear` on the default grid joined with points clustered at the exact body peaks.

    A lightly damped peak is narrower than the grid's step: drawn on the grid alone, the curve
    stays under the peak value its label gives, and under a threshold that the peak exceeds.
    """
    peaks = resonances(vehicle).result.body_peaks
    grid = np.union1d(omega_grid(), analysis.linear.clustered_at(peaks, OMEGA_MIN, OMEGA_MAX))
    return _call(analysis.linear_response, vehicle, grid, 1.0, 1.0)


def speed_bands(vehicle: VehicleParams, threshold: float) -> Computed[analysis.SpeedBands]:
    """The exact bands where the body response ``|x/y0|`` exceeds ``threshold`` (the paper's wavelengths)."""
    return _call(analysis.body_speed_bands, vehicle, float(threshold), analysis.WAVELENGTHS)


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


def steady_sweep(vehicle: VehicleParams, y01: float, y02: float,
                 phase: float = 0.0) -> Computed[analysis.SteadySweep]:
    """The steady-state frequency response (orbits, stability, bifurcations) on the default grid."""
    return _call(analysis.steady_sweep, vehicle, float(y01), float(y02), omega_grid(), **_phase(phase))


def cached_steady_sweep(vehicle: VehicleParams, y01: float, y02: float,
                        phase: float = 0.0) -> Computed[analysis.SteadySweep] | None:
    """:func:`steady_sweep` if the cache has it (never computed here), else None."""
    return _lookup(analysis.steady_sweep, vehicle, float(y01), float(y02), omega_grid(), **_phase(phase))


def ride_run(vehicle: VehicleParams, road: RideRoad) -> Computed[solver.TimeResponse]:
    """The run of the ride view: the time response's own run on the sine road, else the drive over a profile.

    On the sine road this is :func:`time_response` with the same arguments (one
    cache entry for both views); on a profile road :func:`halfcar.drive` at the
    road's speed over the whole profile, keyed by the profile's samples.
    """
    if road.kind == "sine":
        return time_response(vehicle, road.harmonic, road.t_end, road.start)
    return _call(drive, vehicle, road.profile(vehicle.b), float(road.speed))


def _sine_report(vehicle: VehicleParams, road: Road, t_end: float, start: str,
                 rattle: float) -> RideReport:
    return ride_report(time_response(vehicle, road, t_end, start).result, rattle_space=rattle)


def _profile_report(vehicle: VehicleParams, profile: RoadProfile, speed: float,
                    rattle: float) -> RideReport:
    return ride_report(_call(drive, vehicle, profile, speed).result, rattle_space=rattle)


def ride(vehicle: VehicleParams, road: RideRoad, rattle: float) -> Computed[RideReport]:
    """The ride view's report (traces, metrics, spectra) of :func:`ride_run` with ``rattle`` [m].

    Cached by what the numbers depend on: the harmonic road and its run, or the profile's samples
    and the speed; the run itself is the cached :func:`ride_run`.
    """
    if road.kind == "sine":
        return _call(_sine_report, vehicle, road.harmonic, float(road.t_end), road.start, float(rattle))
    return _call(_profile_report, vehicle, road.profile(vehicle.b), float(road.speed), float(rattle))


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
             samples: int, phase: float = 0.0) -> analysis.BifurcationDiagram:
    """The cached function: its arguments are the key; the progress callback is passed beside them."""
    if _peek.get():
        raise _NotCached
    out = analysis.bifurcation_diagram(vehicle, y01, y02, omega, settle=settle, samples=samples,
                                       direction="both", progress=_progress.get(), phase=phase)
    if out is None:
        raise Cancelled
    return out


def bifurcation_grid() -> np.ndarray:
    """The frequency grid of the bifurcation diagram [rad/s]."""
    return analysis.frequency_grid(BIF_OMEGA_MIN, BIF_OMEGA_MAX, BIF_POINTS)


def _bif_args(vehicle: VehicleParams, y01: float, y02: float, phase: float = 0.0) -> tuple:
    extra = (float(phase),) if phase else ()  # the in-phase road keeps its cache key
    return vehicle, float(y01), float(y02), bifurcation_grid(), int(BIF_SETTLE), int(BIF_SAMPLES), *extra


def bifurcation(
    vehicle: VehicleParams,
    y01: float,
    y02: float,
    progress: Progress | None = None,
    cache: ResultCache | None = None,
    phase: float = 0.0,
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
    phase : float
        how far the right road lags the left [rad].

    Raises
    ------
    Cancelled
        when ``progress`` returned False.
    """
    token = _progress.set(progress)
    try:
        return _call(_diagram, *_bif_args(vehicle, y01, y02, phase), cache=cache)
    finally:
        _progress.reset(token)


def cached_bifurcation(vehicle: VehicleParams, y01: float, y02: float, cache: ResultCache | None = None,
                       phase: float = 0.0) -> Computed[analysis.BifurcationDiagram] | None:
    """The bifurcation diagram if the cache has it (never computed here), else None."""
    token = _peek.set(True)
    try:
        return _call(_diagram, *_bif_args(vehicle, y01, y02, phase), cache=cache)
    except _NotCached:
        return None
    finally:
        _peek.reset(token)


# --- the (omega, y0) periodicity map: one cached upward sweep per amplitude -----------------------------

#: Grid sizes of the periodicity map: name -> (frequencies, amplitudes).  "medium" is the default.
PMAP_SIZES = {"coarse": (40, 15), "medium": (60, 24), "fine": (120, 48)}
#: Frequency range of the map [rad/s]; its amplitudes run from ``Y0_MAX / rows`` to ``Y0_MAX`` [m].
PMAP_OMEGA_MIN, PMAP_OMEGA_MAX, PMAP_Y0_MAX = 1.0, 100.0, 0.15
#: Road periods settled / sampled at each cell (those of :func:`halfcar.periodicity_map`).
PMAP_SETTLE, PMAP_SAMPLES = 100, 32
#: Rows computed at once (the kernel releases the GIL; the machine has two cores).
PMAP_THREADS = 2


def pmap_grid(size: str) -> tuple[np.ndarray, np.ndarray]:
    """The frequencies [rad/s] and the equal road amplitudes [m] of the map of grid size ``size``.

    Raises ValueError for a size not in :data:`PMAP_SIZES`.
    """
    if size not in PMAP_SIZES:
        raise ValueError(f"`size` must be one of {', '.join(PMAP_SIZES)}, got {str(size)[:40]!r}")
    points, rows = PMAP_SIZES[size]
    omega = analysis.frequency_grid(PMAP_OMEGA_MIN, PMAP_OMEGA_MAX, points)
    return omega, PMAP_Y0_MAX * np.arange(1, rows + 1) / rows


def _row_args(vehicle: VehicleParams, y0: float, omega: np.ndarray) -> tuple:
    """The cache key of one row: the arguments of :func:`halfcar.fanout.map_rows`'s cached call."""
    return vehicle, float(y0), omega, int(PMAP_SETTLE), int(PMAP_SAMPLES), solver.DEFAULT_OPTIONS


def _assemble(omega: np.ndarray, y0: np.ndarray, rows: list, seconds: float) -> analysis.PeriodicityMap:
    period, lyap, chaotic, lifts = (np.array([r[k] for r in rows]) for k in range(4))
    return analysis.PeriodicityMap(omega=omega, y0=y0, period=period, lyapunov=lyap, chaotic=chaotic,
                                   lifts_off=lifts, compute_seconds=seconds)


def _fan_out_rows(app: Any, vehicle: VehicleParams, y0: np.ndarray, omega: np.ndarray) -> Any:
    """Send one Celery task per row (:func:`halfcar.fanout.map_rows`), first row first: a GroupResult."""
    from celery import group

    from .. import fanout

    args = (fanout.encode(vehicle), fanout.encode(omega), int(PMAP_SETTLE), int(PMAP_SAMPLES),
            fanout.encode(solver.DEFAULT_OPTIONS))
    return group([app.signature(fanout.map_rows.name, args=(args[0], [float(y)], *args[1:])) for y in y0],
                 app=app).apply_async()


def _shared_app() -> Any:
    """The fan-out's Celery application when ``HALFCAR_REDIS_URL`` is set (the shared cache), else None."""
    if shared_url() is None:
        return None
    from .. import fanout

    return fanout.celery_app()


@single_threaded_blas
def periodicity_map(vehicle: VehicleParams, size: str, progress: Progress | None = None,
                    cache: ResultCache | None = None,
                    fan_out: Any = "auto") -> Computed[analysis.PeriodicityMap]:
    """The periodicity map of grid ``size`` (:func:`pmap_grid`), row by row through the cache.

    Each row (one upward sweep at one amplitude, :func:`halfcar.analysis.bifurcation.map_row`)
    is a cache entry of its own -- the entry the Celery fan-out's workers write too -- so a
    cancelled map keeps the rows it finished.  The result equals
    ``halfcar.periodicity_map(vehicle, omega, y0, settle=PMAP_SETTLE, samples=PMAP_SAMPLES)``.

    With a Celery application (``fan_out``; by default the fan-out's own when
    ``HALFCAR_REDIS_URL`` is set) the rows also go out as tasks, first row first,
    while this job works through them from the last row down: a row a worker
    wrote is a cache hit here, and the other way round, so more worker hosts
    shorten the map, and it is finished even when no worker slot is free (a
    job that only waited for its tasks would wait for ever inside the last
    slot).  The tasks left are revoked at the end.

    Parameters
    ----------
    vehicle : VehicleParams
    size : str
        a key of :data:`PMAP_SIZES`.
    progress : callable(done, total), optional
        called with the rows done (cache hits included) after every row; returning False cancels.
    cache : ResultCache, optional
        default :func:`get_cache` (a background worker passes its own).
    fan_out : celery.Celery or None or "auto"
        where to send the rows as tasks too; None: nowhere.

    Raises
    ------
    Cancelled
        when ``progress`` returned False (the rows finished so far stay cached).
    NoSteadyState
        for an undamped car (no attractor to map).
    """
    analysis.bifurcation.check_damped(vehicle)  # before any row goes out as a task
    omega, y0 = pmap_grid(size)
    store = cache or get_cache()
    app = _shared_app() if isinstance(fan_out, str) and fan_out == "auto" else fan_out
    tasks = _fan_out_rows(app, vehicle, y0, omega) if app is not None else None
    start = time.perf_counter()
    rows: list = [None] * y0.size
    hits = [0]
    done = [0]
    lock = threading.Lock()
    stop = threading.Event()

    def one(i: int) -> None:
        if stop.is_set():
            return
        rows[i], hit = store.call(analysis.bifurcation.map_row, *_row_args(vehicle, y0[i], omega))
        with lock:
            done[0] += 1
            hits[0] += hit
            if progress is not None and progress(done[0], y0.size) is False:
                stop.set()

    try:
        with ThreadPoolExecutor(max_workers=PMAP_THREADS) as pool:
            list(pool.map(one, range(y0.size) if tasks is None else range(y0.size - 1, -1, -1)))
    finally:
        if tasks is not None:
            tasks.revoke()
            tasks.forget()
    if stop.is_set():
        raise Cancelled
    seconds = time.perf_counter() - start
    return Computed(_assemble(omega, y0, rows, seconds), seconds, hits[0] == y0.size)


def cached_map_rows(vehicle: VehicleParams, size: str,
                    cache: ResultCache | None = None) -> tuple[analysis.PeriodicityMap, np.ndarray] | None:
    """The rows of the periodicity map that the cache has (never computed here), or None if it has none.

    Returns the map with the missing rows filled as "no period" (their cells
    are not to be shown) and a boolean mask over the amplitude rows, True
    where the row is cached: what a cancelled map finished.
    """
    omega, y0 = pmap_grid(size)
    store = cache or get_cache()
    start = time.perf_counter()
    rows: list = []
    done = np.zeros(y0.size, dtype=bool)
    blank = (np.zeros(omega.size, np.int64), np.full(omega.size, np.nan), np.zeros(omega.size, bool),
             np.zeros(omega.size, bool))
    for i, y in enumerate(y0):
        row, done[i] = store.lookup(analysis.bifurcation.map_row, *_row_args(vehicle, y, omega))
        rows.append(row if done[i] else blank)
    if not done.any():
        return None
    return _assemble(omega, y0, rows, time.perf_counter() - start), done


def cached_periodicity_map(vehicle: VehicleParams, size: str,
                           cache: ResultCache | None = None) -> Computed[analysis.PeriodicityMap] | None:
    """The periodicity map if the cache has every row of it (never computed here), else None."""
    start = time.perf_counter()
    got = cached_map_rows(vehicle, size, cache)
    if got is None or not got[1].all():
        return None
    seconds = time.perf_counter() - start
    return Computed(got[0], seconds, True)


def boundaries(vehicle: VehicleParams, cache: ResultCache | None = None
               ) -> tuple[analysis.OnsetResult, analysis.RestOnset]:
    """The steady onset and the first lift-off from rest (:func:`onset`, :func:`rest_onset`) in ``cache``.

    A background worker passes its own cache (not the parent's connection).
    """
    return (_call(analysis.liftoff_onset, vehicle, omega_grid(), cache=cache).result,
            _call(analysis.rest_onset, vehicle, omega_grid(), cache=cache).result)


def cached_boundaries(vehicle: VehicleParams, cache: ResultCache | None = None
                      ) -> tuple[analysis.OnsetResult, analysis.RestOnset] | None:
    """:func:`boundaries` if the cache has both (never computed here), else None."""
    store = cache or get_cache()
    onset, hit = store.lookup(analysis.liftoff_onset, vehicle, omega_grid())
    rest, hit_rest = store.lookup(analysis.rest_onset, vehicle, omega_grid())
    return (onset, rest) if hit and hit_rest else None
