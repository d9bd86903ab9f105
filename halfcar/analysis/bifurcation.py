"""Bifurcation diagram: stroboscopic samples against the road frequency, by brute force.

For each frequency of a grid the motion settles (continuing the state from
the previous frequency, as a slow sweep of a real road would), then ``M``
stroboscopic (Poincare) samples ``w(k T)`` are recorded.  Sweeping up and
down shows hysteresis and coexisting attractors.  Each frequency is
classified by the attractor the sweep reaches:

* **period n** (n <= 16): the samples repeat with period n *and* Newton
  converges from them to a *stable* period-n orbit -- an unstable orbit that
  Newton may find inside a chaotic attractor does not count;
* **non-periodic** otherwise, with the largest Lyapunov exponent estimated
  over the sampled periods from the exact tangent dynamics (Benettin:
  one tangent vector, renormalised every road period).  Only an exponent
  clearly above its finite-time noise (:data:`CHAOS_MARGIN`) is called
  chaotic.

:func:`periodicity_map` classifies a grid of (omega, y0) the same way.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _kernels
from ..flow import ExactFlow, single_threaded_blas
from ..params import Road, VehicleParams, check_int, check_real, check_vehicle
from ..solver import DEFAULT_OPTIONS, BudgetError, SolverOptions, linear_steady_state, sweep_flow
from .linear import as_omegas, frequency_grid
from .orbits import MAX_PERIOD, REPEAT_TOL, PeriodicOrbit, Shooter, repetition_defects

__all__ = [
    "CHAOS_MARGIN",
    "DIRECTIONS",
    "BifurcationDiagram",
    "NoSteadyState",
    "PeriodicityMap",
    "bifurcation_diagram",
    "check_damped",
    "classify_attractor",
    "periodicity_map",
]

DIRECTIONS = ("up", "down")
#: A finite-time Lyapunov exponent counts as positive when ``lambda * (sampled time) > CHAOS_MARGIN``:
#: the tangent vector then grew by e^5 ~ 150 beyond the O(1) fluctuation a torus or a long period gives.
CHAOS_MARGIN = 5.0
#: Sampled periods skipped while the tangent vector aligns with the most unstable direction.
ALIGN_PERIODS = 8
#: Extra settling rounds for a contracting motion that is not yet periodic (slow transients).
EXTRA_ROUNDS = 2
#: A flipped orbit's period-doubled partner is searched by Newton only while |mu| < this.
FLIP_REACH = 1.5
#: Displacements tried to reach the period-doubled partner, in road amplitudes (and their rates).
FLIP_STARTS = (1e-3, 4e-3, 1.6e-2, 6.4e-2, 0.25)
#: Extensions of a positive but not yet decisive Lyapunov estimate, ``samples`` periods each.
EXTRA_LYAPUNOV = 3
#: A generic start for the tangent vector (not orthogonal to any mode by accident).
_TANGENT_START = np.array([0.37, -0.51, 0.29, 0.43, -0.22, 0.18, -0.34, 0.41])
Progress = Callable[[int, int], None]
#: A diagram's step budget, in units of ``SolverOptions.max_sweep_steps`` (the default diagram, 400
#: frequencies both ways, takes about 5.6e6 steps; the budget, 2e8, a few minutes on one core).
BIFURCATION_BUDGET = 4


@dataclass(frozen=True)
class Attractor:
    """What the motion settles on at one frequency.

    Attributes
    ----------
    period : int or None
        least period of the stable orbit, in road periods; None if non-periodic.
    lyapunov : float
        largest Lyapunov exponent [1/s]: from the Floquet multipliers
        (``ln |mu_max| / (n T)``) where periodic, Benettin's estimate otherwise.
    chaotic : bool
        non-periodic with a clearly positive exponent.
    samples : ndarray, shape (M, 8)
        the stroboscopic samples ``w(k T)`` after settling.
    period_peaks : ndarray, shape (M, 4)
        peak ``|q_j|`` within each sampled road period [m, rad].
    orbit : ndarray, shape (n, 8)
        the stable orbit's exact Poincare points (empty when non-periodic).
    amplitude : ndarray, shape (4,)
        peak ``|q_j|`` over the orbit, or over all sampled periods when non-periodic.
    multipliers : ndarray of complex, shape (8,)
        Floquet multipliers of the orbit (NaN when non-periodic).
    n_events : int
        lift-offs and touch-downs per orbit (periodic) or over the sampled periods.
    airborne : ndarray, shape (2,)
        fraction of the orbit (or of the sampled periods) each wheel is in the air [-].
    final : ndarray, shape (8,)
        the state after the last sample (to continue from).
    """

    period: int | None
    lyapunov: float
    chaotic: bool
    samples: NDArray[np.float64]
    period_peaks: NDArray[np.float64]
    orbit: NDArray[np.float64]
    amplitude: NDArray[np.float64]
    multipliers: NDArray[np.complex128]
    n_events: int
    airborne: NDArray[np.float64]
    final: NDArray[np.float64]


class NoSteadyState(ValueError):
    """The car has no steady state or attractor to find (:func:`check_damped`)."""


def check_damped(vehicle: VehicleParams) -> None:
    """:class:`NoSteadyState` for an undamped car (``c = 0``): nothing settles, no attractor to find.

    Without damping nothing dissipates energy (a tyre that leaves the road
    and lands again is a spring too): the free oscillations that the start
    excites never decay, and what a settle time shows is where the motion
    happens to be by then, not a steady state.
    """
    if not check_vehicle(vehicle).c > 0.0:
        raise NoSteadyState("without damping (`c` = 0) no motion settles: there is no steady state or "
                            "attractor to find (the linear response and the paper's window measurement still "
                            "apply)")


def _candidates(states: NDArray[np.float64], hint: int | None) -> list[int]:
    """Periods worth a Newton attempt, most likely first.

    The smallest period whose stroboscopic samples repeat as well as the best
    one does; then, next to a bifurcation where the transient decays too
    slowly for the samples to repeat, the previous frequency's period, its
    double and its half.
    """
    top = min(MAX_PERIOD, (states.shape[0] - 1) // 2)
    defects = repetition_defects(states, top)
    out: list[int] = []
    best = float(np.min(defects))
    if best < REPEAT_TOL:
        out.append(next(n + 1 for n in range(top) if defects[n] <= max(10.0 * best, 1e-9)))
    if hint:
        out.extend(n for n in (hint, 2 * hint, hint // 2) if 1 <= n <= top)
    return list(dict.fromkeys(out))


def _near(z: NDArray[np.float64], states: NDArray[np.float64]) -> bool:
    """Whether Newton's orbit point ``z`` lies among the samples it started from (not another attractor)."""
    spread = np.ptp(states, axis=0) + 1e-9 * (1.0 + np.abs(states).max(axis=0))
    return bool(np.max(np.abs(z - states[-1]) / spread) <= 1.0)


def _flip_partner(shooter: Shooter, orbit: PeriodicOrbit,
                  states: NDArray[np.float64]) -> PeriodicOrbit | None:
    """The period-2n orbit born where ``orbit`` (period n) lost stability through -1, if stable.

    Only while the samples ``states`` already repeat with period 2n: the
    motion is then on its way from the unstable orbit to its partner (just past
    a doubling, where it leaves slowly).  Samples that do not repeat are
    another motion -- chaos next to an unstable period-n orbit, where a stable
    period-2n orbit may exist far from it but is not what the motion does.
    Newton on ``P^(2n)`` from the unstable orbit displaced along the eigenvector
    of its flip multiplier by a growing distance (the new orbit's distance
    grows like the square root of the distance from the doubling, which is
    not known here): the first start that converges to a stable least-period
    2n orbit wins.
    """
    n = orbit.period or 0
    if orbit.instability != "flip" or 2 * n > MAX_PERIOD or abs(orbit.multipliers[0]) > FLIP_REACH:
        return None  # far from the doubling the partner is far too: settling finds it, not Newton
    if states.shape[0] < 4 * n + 1 or repetition_defects(states, 2 * n)[2 * n - 1] >= REPEAT_TOL:
        return None  # (seen: Table 1 at 74-75.4 rad/s, chaotic samples, 2n-defects 0.8-0.96)
    mu, vecs = np.linalg.eig(orbit.monodromy)
    k = int(np.argmin(np.abs(mu + 1.0) + 10.0 * np.abs(mu.imag)))
    road = shooter.road
    y = max(road.y01, road.y02, 1e-4)
    sigma = np.r_[np.full(4, y), np.full(4, y * shooter.omega)]  # road amplitude, and its rate
    v = np.real(vecs[:, k]) / sigma
    v = sigma * v / np.abs(v).max()
    # The samples sit on the unstable orbit, not yet on its partner: no _near test here.
    for scale in FLIP_STARTS:
        result = shooter.newton(orbit.state + scale * v, 2 * n, max_iter=12)
        if result.converged:
            partner = shooter.orbit(result, 2 * n)
            if partner.stable and partner.period == 2 * n:
                return partner
    return None


def _stable_orbit(shooter: Shooter, states: NDArray[np.float64], hint: int | None) -> PeriodicOrbit | None:
    """The stable periodic orbit the samples belong to, or None."""
    flipped: set[int] = set()
    for n in _candidates(states, hint):
        result = shooter.newton(states[-1], n, max_iter=10)
        if not result.converged or not _near(result.z, states):
            continue
        orbit = shooter.orbit(result, n)
        if orbit.stable:
            return orbit
        if orbit.period not in flipped:
            flipped.add(orbit.period)
            partner = _flip_partner(shooter, orbit, states)
            if partner is not None:
                return partner
    return None


def _exponent(shooter: Shooter, run, total: float, elapsed: float, samples: int) -> tuple[float, bool]:
    """Benettin's largest exponent [1/s] and whether it is clearly positive.

    A positive estimate that has not yet grown the tangent vector by
    ``e^CHAOS_MARGIN`` is carried on, ``samples`` periods at a time (at most
    :data:`EXTRA_LYAPUNOV` times), from the run's end state and tangent.
    """
    lam = total / elapsed if elapsed > 0 else math.nan
    z, tangent = run.final, run.tangent
    for _ in range(EXTRA_LYAPUNOV):
        if not 0 < lam * elapsed <= CHAOS_MARGIN:
            break
        more = shooter.iterate(z, samples, tangent=_kernels.TANGENT_VECTOR, tangent_init=tangent)
        total += more.lyapunov_sum[0]
        elapsed += more.lyapunov_sum[1]
        lam = total / elapsed
        z, tangent = more.final, more.tangent
    return lam, bool(lam * elapsed > CHAOS_MARGIN)


def classify_attractor(shooter: Shooter, z: NDArray[np.float64], settle: int, samples: int,
                       hint: int | None = None, extra_rounds: int = EXTRA_ROUNDS) -> Attractor:
    """Settle ``settle`` periods from ``z``, sample ``samples`` periods, and say what the motion is.

    ``hint`` (e.g. the period found at the previous frequency) is tried early.
    A motion that contracts (negative exponent) but is not yet periodic --
    next to a bifurcation, where the transient decays slowly -- settles for
    ``4 max(settle, samples)`` more periods, at most ``extra_rounds`` times.
    """
    start = shooter.iterate(z, settle).final if settle > 0 else np.asarray(z, float)
    tangent = np.column_stack([_TANGENT_START, np.zeros((8, 7))])
    for attempt in range(extra_rounds + 1):
        run = shooter.iterate(start, samples, tangent=_kernels.TANGENT_VECTOR,
                              lyapunov_from=min(ALIGN_PERIODS, samples // 4), tangent_init=tangent,
                              period_peaks=True)
        states = run.states[1:]
        orbit = _stable_orbit(shooter, states, hint)
        if orbit is not None:
            lam = math.log(float(np.abs(orbit.multipliers).max())) / (orbit.period * shooter.period)
            return Attractor(period=orbit.period, lyapunov=lam, chaotic=False, samples=states,
                             period_peaks=run.stop_peaks, orbit=orbit.points, amplitude=orbit.amplitude,
                             multipliers=orbit.multipliers, n_events=orbit.n_events, airborne=orbit.airborne,
                             final=run.final.copy())
        total, elapsed = run.lyapunov_sum
        lam, chaotic = _exponent(shooter, run, total, elapsed, samples)
        if not lam < 0 or attempt == extra_rounds:
            break  # only a contracting motion may be a periodic orbit still settling
        start = shooter.iterate(run.final, 4 * max(settle, samples)).final
    return Attractor(period=None, lyapunov=lam, chaotic=chaotic, samples=states,
                     period_peaks=run.stop_peaks, orbit=np.empty((0, 8)),
                     amplitude=run.stop_peaks.max(axis=0), multipliers=np.full(8, np.nan + 0j),
                     n_events=run.n_events, airborne=run.airborne / (samples * shooter.period),
                     final=run.final.copy())


@dataclass(frozen=True)
class BifurcationDiagram:
    """Stroboscopic samples against the road frequency, swept up and/or down.

    Attributes
    ----------
    vehicle : VehicleParams
    y01, y02 : float
        road amplitudes [m].
    omega : ndarray, shape (k,)
        road frequencies, increasing [rad/s].
    directions : tuple of str
        ``"up"`` and/or ``"down"``: the order the grid was swept in.
    settle, n_samples : int
        road periods settled at each frequency, and periods sampled.
    samples : ndarray, shape (d, k, M, 8)
        ``w(k T)`` after settling, per direction and frequency (index by
        increasing omega for both directions) [m, rad, m/s, rad/s].
    period_peaks : ndarray, shape (d, k, M, 4)
        peak ``|q_j|`` in each sampled road period [m, rad].
    period : ndarray of int, shape (d, k)
        least period of the stable orbit reached; 0 where non-periodic.
    lyapunov : ndarray, shape (d, k)
        largest Lyapunov exponent [1/s] (from the multipliers where periodic).
    chaotic : ndarray of bool, shape (d, k)
    compute_seconds : float
    """

    vehicle: VehicleParams
    y01: float
    y02: float
    omega: NDArray[np.float64]
    directions: tuple[str, ...]
    settle: int
    n_samples: int
    samples: NDArray[np.float64]
    period_peaks: NDArray[np.float64]
    period: NDArray[np.int64]
    lyapunov: NDArray[np.float64]
    chaotic: NDArray[np.bool_]
    compute_seconds: float

    def points(self) -> list[dict]:
        """One record per (omega, direction): ``omega, direction, period`` (None if non-periodic),
        ``lyapunov`` [1/s] (None where periodic), ``chaotic``."""
        out = []
        for d, name in enumerate(self.directions):
            for i, w in enumerate(self.omega):
                n = int(self.period[d, i])
                out.append({"omega": float(w), "direction": name, "period": n or None,
                            "lyapunov": None if n else float(self.lyapunov[d, i]),
                            "chaotic": bool(self.chaotic[d, i])})
        return out

    def columns(self) -> dict[str, NDArray]:
        """CSV columns, one row per Poincare sample: ``omega, direction, sample, x, phi, x1, x2``.

        ``direction`` is 0 for "up" and 1 for "down" in the numeric table;
        :func:`halfcar.tables.to_csv` writes it as given.
        """
        d, k, m, _ = self.samples.shape
        dirs = np.repeat(np.array([DIRECTIONS.index(n) for n in self.directions]), k * m)
        cols: dict[str, NDArray] = {
            "omega": np.tile(np.repeat(self.omega, m), d),
            "direction": dirs.astype(np.int64),
            "sample": np.tile(np.arange(m, dtype=np.int64), d * k),
        }
        for j, name in enumerate(("x", "phi", "x1", "x2")):
            cols[name] = self.samples[..., j].reshape(-1)
        return cols


def _sweep_direction(flow: ExactFlow, vehicle: VehicleParams, y01: float, y02: float,
                     omegas: NDArray[np.float64], settle: int, samples: int, options: SolverOptions,
                     tick: Callable[[], bool], phase: float = 0.0) -> list[Attractor] | None:
    """Classify every frequency in the order given, continuing the state; None if cancelled."""
    out: list[Attractor] = []
    try:
        z = linear_steady_state(flow.systems, float(omegas[0]))
    except ValueError:
        z = np.zeros(8)
    hint = None
    for w in omegas:
        shooter = Shooter(flow, vehicle, Road(y01, y02, float(w), phase), 0.0, options)
        att = classify_attractor(shooter, z, settle, samples, hint)
        out.append(att)
        z, hint = att.final, att.period
        if not tick():
            return None
    return out


@single_threaded_blas
def bifurcation_diagram(
    vehicle: VehicleParams,
    y01: float,
    y02: float | None = None,
    omega: ArrayLike | None = None,
    *,
    settle: int = 200,
    samples: int = 64,
    direction: str = "both",
    progress: Progress | None = None,
    phase: float = 0.0,
    options: SolverOptions = DEFAULT_OPTIONS,
) -> BifurcationDiagram | None:
    """Stroboscopic samples against omega, swept up, down or both (the two sweeps run in parallel).

    Parameters
    ----------
    vehicle : VehicleParams
    y01 : float
        left road amplitude [m].
    y02 : float, optional
        right road amplitude [m]; default ``y01``.
    omega : array_like, optional
        road frequencies [rad/s]; default 1-100 rad/s, 400 points.  Sorted.
    settle : int
        road periods to settle at each frequency (0..100000).
    samples : int
        road periods sampled after settling (4..4096).
    direction : {"up", "down", "both"}
    progress : callable(done, total), optional
        called after every frequency; return False to cancel (then the
        function returns None).
    phase : float
        lag of the right road behind the left [rad].
    options : SolverOptions

    Returns
    -------
    BifurcationDiagram, or None when cancelled.

    Raises
    ------
    BudgetError
        if the settling and sampling alone would take more than
        ``BIFURCATION_BUDGET * options.max_sweep_steps`` exact steps.
    """
    y01 = check_real("y01", y01)
    y02 = y01 if y02 is None else check_real("y02", y02)
    check_damped(vehicle)
    omegas = frequency_grid() if omega is None else np.sort(as_omegas(omega))
    settle = check_int("settle", settle, 0, 100_000)
    samples = check_int("samples", samples, 4, 4096)
    if direction not in ("up", "down", "both"):
        raise ValueError(f"`direction` must be 'up', 'down' or 'both', got {direction!r}")
    directions = DIRECTIONS if direction == "both" else (direction,)
    start = time.perf_counter()
    phase = check_real("phase", phase)
    flow, levels = sweep_flow(vehicle, y01, y02, omegas, (0.0, -phase), options=options)
    periods = (settle + samples) * 2.0 * np.pi / omegas  # settling and sampling alone [s]
    steps = len(directions) * float(np.sum(np.ceil(periods / flow.steps[levels])))
    if steps > BIFURCATION_BUDGET * options.max_sweep_steps:
        raise BudgetError(
            f"the diagram needs at least {steps:.3g} steps, over the budget of "
            f"{BIFURCATION_BUDGET * options.max_sweep_steps:.3g}; use fewer `settle` or `samples` periods, "
            "fewer frequencies or one direction"
        )
    total = len(directions) * len(omegas)
    done = [0]
    lock = threading.Lock()
    cancelled = threading.Event()

    def tick() -> bool:
        with lock:
            done[0] += 1
            if progress is not None and progress(done[0], total) is False:
                cancelled.set()
        return not cancelled.is_set()

    orders = {"up": omegas, "down": omegas[::-1]}
    with ThreadPoolExecutor(max_workers=len(directions)) as pool:
        futures = {d: pool.submit(_sweep_direction, flow, vehicle, y01, y02, orders[d], settle, samples,
                                  options, tick, phase) for d in directions}
        results = {d: f.result() for d, f in futures.items()}
    if cancelled.is_set() or any(r is None for r in results.values()):
        return None
    per_dir = [results[d] if d == "up" else results[d][::-1] for d in directions]
    return BifurcationDiagram(
        vehicle=vehicle, y01=y01, y02=y02, omega=omegas, directions=directions, settle=settle,
        n_samples=samples,
        samples=np.array([[a.samples for a in r] for r in per_dir]),
        period_peaks=np.array([[a.period_peaks for a in r] for r in per_dir]),
        period=np.array([[a.period or 0 for a in r] for r in per_dir], dtype=np.int64),
        lyapunov=np.array([[a.lyapunov for a in r] for r in per_dir]),
        chaotic=np.array([[a.chaotic for a in r] for r in per_dir]),
        compute_seconds=time.perf_counter() - start,
    )


@dataclass(frozen=True)
class PeriodicityMap:
    """The attractor's period over a grid of road frequency and amplitude (upward sweeps).

    Attributes
    ----------
    omega : ndarray, shape (k,)
        road frequencies [rad/s].
    y0 : ndarray, shape (r,)
        equal road amplitudes [m].
    period : ndarray of int, shape (r, k)
        least period reached; 0 where non-periodic.
    lyapunov : ndarray, shape (r, k)
        largest Lyapunov exponent [1/s].
    chaotic : ndarray of bool, shape (r, k)
    lifts_off : ndarray of bool, shape (r, k)
        whether a wheel leaves the road on the attractor.
    compute_seconds : float
    """

    omega: NDArray[np.float64]
    y0: NDArray[np.float64]
    period: NDArray[np.int64]
    lyapunov: NDArray[np.float64]
    chaotic: NDArray[np.bool_]
    lifts_off: NDArray[np.bool_]
    compute_seconds: float


def map_row(vehicle: VehicleParams, y0: float, omegas: NDArray[np.float64], settle: int, samples: int,
            options: SolverOptions = DEFAULT_OPTIONS) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """One row of :func:`periodicity_map`: (period, lyapunov, chaotic, lifts_off) over ``omegas``.

    Raises :class:`NoSteadyState` for an undamped car (a row computed alone -- by the
    dashboard's map or a Celery worker -- is refused as the whole map is).
    """
    check_damped(vehicle)
    flow, _ = sweep_flow(vehicle, y0, y0, omegas, options=options)
    row = _sweep_direction(flow, vehicle, y0, y0, omegas, settle, samples, options, lambda: True)
    assert row is not None  # never cancelled from inside
    return (np.array([a.period or 0 for a in row], np.int64), np.array([a.lyapunov for a in row]),
            np.array([a.chaotic for a in row]), np.array([a.n_events > 0 for a in row]))


@single_threaded_blas
def periodicity_map(
    vehicle: VehicleParams,
    omega: ArrayLike,
    y0: Sequence[float] | ArrayLike,
    *,
    settle: int = 100,
    samples: int = 32,
    progress: Progress | None = None,
    options: SolverOptions = DEFAULT_OPTIONS,
) -> PeriodicityMap | None:
    """Classify the attractor on a grid of (omega, y0): one upward sweep per amplitude.

    Rows run two at a time (the kernel releases the GIL).  ``progress(done,
    total)`` is called after every row; returning False cancels (None is
    returned).
    """
    check_damped(vehicle)
    omegas = np.sort(as_omegas(omega))
    amplitudes = np.array([check_real("y0", v) for v in np.atleast_1d(np.asarray(y0, dtype=float))])
    if not 1 <= amplitudes.size <= 1000:
        raise ValueError(f"`y0` must hold 1 to 1000 amplitudes, got {amplitudes.size}")
    settle = check_int("settle", settle, 0, 100_000)
    samples = check_int("samples", samples, 4, 4096)
    start = time.perf_counter()
    rows: list = [None] * amplitudes.size
    done = [0]
    lock = threading.Lock()
    cancelled = threading.Event()

    def one(i: int) -> None:
        if cancelled.is_set():
            return
        rows[i] = map_row(vehicle, float(amplitudes[i]), omegas, settle, samples, options)
        with lock:
            done[0] += 1
            if progress is not None and progress(done[0], amplitudes.size) is False:
                cancelled.set()

    with ThreadPoolExecutor(max_workers=2) as pool:
        list(pool.map(one, range(amplitudes.size)))
    if cancelled.is_set():
        return None
    period, lyap, chaotic, lifts = (np.array([r[k] for r in rows]) for k in range(4))
    return PeriodicityMap(omega=omegas, y0=amplitudes, period=period, lyapunov=lyap, chaotic=chaotic,
                          lifts_off=lifts, compute_seconds=time.perf_counter() - start)
