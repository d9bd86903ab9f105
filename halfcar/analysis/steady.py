"""The steady-state frequency response with lift-off: branches, stability, bifurcations.

What a slow upward sweep of a real road settles on, frequency by frequency,
computed as orbits rather than read off a short window:

* the **period-1 branch** is continued over the whole grid by Newton on the
  stroboscopic map (predictor: the secant through the previous two orbits),
  stable or not, so an unstable stretch can be drawn dashed; where its
  stability changes, the bifurcation is located to ``1e-7`` rad/s by Brent's
  method on ``|mu|_max - 1`` and named by its critical multiplier (-1:
  period doubling, +1: fold, complex pair: torus);
* the **attractor** is followed from the linear steady state upwards: its
  period-n orbit is continued while it stays stable; when it loses
  stability the motion settles onto the next attractor, which is classified
  (period n, or non-periodic with its Lyapunov exponent) as in
  :mod:`.bifurcation`;
* the **steady onset** -- where the period-1 orbit first grazes the road --
  is the root of ``y0 |H_i(omega) - 1| = x_Ti`` on the exact linear response,
  which is the orbit there; a grazing after a wheel is already in the air is
  located on the continued orbits (their largest tyre extension against
  ``x_Ti``), not on the linear response.
"""

from __future__ import annotations

import math
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import scipy.optimize
from numpy.typing import ArrayLike, NDArray

from ..flow import single_threaded_blas
from ..model import natural_frequencies
from ..params import VehicleParams, check_int, check_real
from ..solver import DEFAULT_OPTIONS, SolverOptions, check_inputs, linear_steady_state, sweep_flow
from .bifurcation import check_damped, classify_attractor
from .continuation import OMEGA_TOL, Bifurcation, BranchTracer
from .linear import as_omegas, clustered_at, frequency_grid, linear_response
from .orbits import PeriodicOrbit

__all__ = ["Branch", "SteadySweep", "grazing_omegas", "steady_sweep"]

#: Deep in an unstable stretch (|mu|max above COARSE_ABOVE) the period-1 branch is computed at
#: every COARSE-th grid point only: it is drawn, dashed, but nothing there is the steady response.
COARSE = 4
COARSE_ABOVE = 1.2


@dataclass(frozen=True)
class Branch:
    """A branch of periodic orbits continued in omega.

    Attributes
    ----------
    period : int
        road periods per orbit.
    omega : ndarray, shape (m,)
        frequencies where the orbit was computed [rad/s].
    amplitude : ndarray, shape (m, 4)
        peak ``|x|, |phi|, |x1|, |x2|`` over the orbit [m, rad, m, m].
    stable : ndarray of bool, shape (m,)
    max_multiplier : ndarray, shape (m,)
        largest Floquet multiplier modulus [-].
    lifts_off : ndarray of bool, shape (m,)
        whether a wheel leaves the road on the orbit.
    """

    period: int
    omega: NDArray[np.float64]
    amplitude: NDArray[np.float64]
    stable: NDArray[np.bool_]
    max_multiplier: NDArray[np.float64]
    lifts_off: NDArray[np.bool_]


@dataclass(frozen=True)
class SteadySweep:
    """The steady-state frequency response with lift-off (the attractor of an upward sweep).

    Attributes
    ----------
    vehicle : VehicleParams
    y01, y02 : float
        road amplitudes [m].
    omega : ndarray, shape (k,)
        road frequencies, increasing [rad/s].
    linear : ndarray, shape (k, 4)
        linear steady-state amplitudes (no lift-off) [m, rad, m, m].
    period : ndarray of int, shape (k,)
        least period of the stable orbit reached, in road periods; 0 where
        no periodic attractor was found.
    stable : ndarray of bool, shape (k,)
        a stable periodic attractor was found (``period > 0``).
    amplitude : ndarray, shape (k, 4)
        peak ``|q_j|`` over the attractor's orbit; where non-periodic, over
        all sampled road periods [m, rad, m, m].
    period_peaks : tuple of ndarray, each shape (m_i, 4)
        peak ``|q_j|`` within each road period of the orbit (n values) or of
        the sampled motion (the cloud drawn where non-periodic).
    airborne : ndarray, shape (k, 2)
        fraction of the orbit (or the sampled periods) each wheel is in the air [-].
    lyapunov : ndarray, shape (k,)
        largest Lyapunov exponent [1/s] (from the multipliers where periodic).
    chaotic : ndarray of bool, shape (k,)
    multipliers : ndarray of complex, shape (k, 8)
        Floquet multipliers of the attractor (NaN where non-periodic).
    state : ndarray, shape (k, 8)
        the attractor's state ``[q, q_dot]`` at a multiple of the road period: a point of its
        orbit (``halfcar.periodic_orbit(..., initial=state)`` finds that very orbit), else the
        last sampled state [m, rad, m/s, rad/s].
    branch : Branch
        the period-1 branch, stable and unstable.
    bifurcations : tuple of Bifurcation
        grazing points and located stability changes, by omega.
    jump : ndarray of bool, shape (k,)
        the attractor here is not the continuation of the previous one: its
        orbit ended (a fold, or a bend Newton could not pass) and the motion
        settled elsewhere -- the response jumps between the two frequencies.
    compute_seconds : float
    steady_onset : float or None
        the lowest frequency where the steady motion of an upward sweep lifts
        a wheel [rad/s] (the linear steady state's first lift-off); None if
        none lifts in the range, or one already lifts at its first frequency.
    """

    vehicle: VehicleParams
    y01: float
    y02: float
    omega: NDArray[np.float64]
    linear: NDArray[np.float64]
    period: NDArray[np.int64]
    stable: NDArray[np.bool_]
    amplitude: NDArray[np.float64]
    period_peaks: tuple[NDArray[np.float64], ...]
    airborne: NDArray[np.float64]
    lyapunov: NDArray[np.float64]
    chaotic: NDArray[np.bool_]
    multipliers: NDArray[np.complex128]
    state: NDArray[np.float64]
    branch: Branch
    bifurcations: tuple[Bifurcation, ...]
    jump: NDArray[np.bool_]
    compute_seconds: float
    steady_onset: float | None

    @property
    def separation(self) -> NDArray[np.float64]:
        """The steady amplitudes, under the name the window sweep uses (shape (k, 4))."""
        return self.amplitude

    def columns(self) -> dict[str, NDArray]:
        """CSV columns: ``omega, *_linear, *_separation, airborne1, airborne2, period, stable``.

        ``*_separation`` is the steady amplitude (the largest per-period peak
        where non-periodic); ``period`` 0 means no periodic attractor.
        """
        cols: dict[str, NDArray] = {"omega": self.omega}
        names = ("x", "phi", "x1", "x2")
        for i, name in enumerate(names):
            cols[f"{name}_linear"] = self.linear[:, i]
        for i, name in enumerate(names):
            cols[f"{name}_separation"] = self.amplitude[:, i]
        cols["airborne1"] = self.airborne[:, 0]
        cols["airborne2"] = self.airborne[:, 1]
        cols["period"] = self.period
        cols["stable"] = self.stable.astype(np.int64)
        return cols


def grazing_omegas(vehicle: VehicleParams, y01: float, y02: float, omegas: NDArray[np.float64],
                   phase: float = 0.0) -> list[tuple[float, int, bool]]:
    """Grazings of the period-1 orbit where it is the linear steady state, in the grid's range.

    Returns ``(omega, wheel (1|2), rising)`` for every root of
    ``e_i(omega) = |X_i(omega) - R_i| - x_Ti`` (the linear tyre extension's
    amplitude against the static compression; ``rising``: lift-off starts
    above it) at which the other tyre stays on the road: there the linear
    steady state *is* the period-1 orbit, so the root is its grazing,
    exactly.  A root at which the other wheel is already in the air is not a
    grazing of any orbit (the orbit there is not the linear one);
    :func:`steady_sweep` locates those on the continued branch instead.

    A band of lift-off can be far narrower than the grid: where ``y0`` only
    just exceeds a local minimum of the lift-off amplitude ``y0*(omega)``, the
    extension's peak barely crosses ``x_Ti``.  So the roots are bracketed on
    the grid refined fourfold, with points clustered at the natural
    frequencies (lightly damped peaks are narrower than any grid) and every
    local maximum of ``e_i`` polished by Brent's method -- a peak above zero
    brackets both ends of its band -- then located by Brent's root finder.
    """
    x_T = np.asarray(vehicle.static_compressions)
    lo, hi = float(omegas[0]), float(omegas[-1])
    near = clustered_at(natural_frequencies(vehicle), lo, hi)
    grid = np.unique(np.concatenate([omegas, np.linspace(lo, hi, 4 * len(omegas)), near]))

    def excess(w: float | NDArray) -> NDArray:
        w = np.atleast_1d(w)
        chunks = np.array_split(w, -(-w.size // 50_000))  # (the refined grid may exceed a user grid's limit)
        tyre = np.concatenate([linear_response(vehicle, chunk, y01, y02, phase).tyre for chunk in chunks])
        return np.abs(tyre) - x_T

    f_grid = excess(grid)
    peaks = []
    for i in range(2):
        f = f_grid[:, i]
        for j in np.flatnonzero((f[1:-1] > f[:-2]) & (f[1:-1] >= f[2:]) & (f[1:-1] < 0.0)) + 1:
            res = scipy.optimize.minimize_scalar(lambda w, i=i: -float(excess(w)[0, i]),
                                                 bracket=(grid[j - 1], grid[j], grid[j + 1]), method="brent",
                                                 tol=1e-12)
            if -res.fun > 0.0 and lo < res.x < hi:
                peaks.append(float(res.x))
    if peaks:
        grid = np.unique(np.concatenate([grid, peaks]))
        f_grid = excess(grid)
    out = []
    for i in range(2):
        f = f_grid[:, i]
        for j in np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0):
            root = scipy.optimize.brentq(lambda w, i=i: float(excess(w)[0, i]), grid[j], grid[j + 1],
                                         xtol=OMEGA_TOL, rtol=1e-14)
            other = float(excess(root)[0, 1 - i])
            if other <= 1e-9 * x_T[1 - i]:  # the other tyre loaded (or grazing with it: a symmetric car)
                out.append((float(root), i + 1, bool(f[j + 1] > 0)))
    return sorted(out)


def _first_lift(vehicle: VehicleParams, y01: float, y02: float, omegas: NDArray[np.float64], phase: float,
                grazings: list[tuple[float, int, bool]]) -> float:
    """The steady onset: the lowest ``omega`` of the grid's range where the linear steady state lifts a wheel.

    Below it both tyres stay down on the linear steady state, which is then
    the period-1 orbit -- the only one without lift-off, and stable -- and
    what a slow upward sweep follows: its first grazing (of ``grazings``,
    :func:`grazing_omegas`) is where the steady motion first leaves the
    road.  Grazings of period-1 orbits on other sheets of a folded branch,
    where a wheel is already in the air, lie on orbits an upward sweep does
    not reach first.  ``inf`` when no wheel lifts in the range, ``-inf`` when
    one already lifts at its first frequency (the onset is below the range).
    """
    first = linear_response(vehicle, omegas[:1], y01, y02, phase)
    if np.any(np.abs(first.tyre[0]) >= np.asarray(vehicle.static_compressions)):
        return -math.inf
    return min((w for w, _, starts in grazings if starts), default=math.inf)


@single_threaded_blas
def steady_sweep(
    vehicle: VehicleParams,
    y01: float,
    y02: float | None = None,
    omega: ArrayLike | None = None,
    *,
    settle: int = 60,
    samples: int = 64,
    phase: float = 0.0,
    options: SolverOptions = DEFAULT_OPTIONS,
) -> SteadySweep:
    """The steady-state frequency response with wheel-road separation.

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
        road periods the motion settles for where the attractor's orbit
        cannot simply be continued (after a bifurcation, in chaos).
    samples : int
        road periods sampled there (the cloud of per-period peaks).
    phase : float
        lag of the right road behind the left [rad].
    options : SolverOptions

    Returns
    -------
    SteadySweep
    """
    check_inputs(vehicle, options)
    check_damped(vehicle)
    y01 = check_real("y01", y01)
    y02 = y01 if y02 is None else check_real("y02", y02)
    omegas = frequency_grid() if omega is None else np.sort(as_omegas(omega))
    repeated = omegas[:-1][np.diff(omegas) == 0.0]
    if repeated.size:
        raise ValueError(f"`omega` must not repeat a frequency, got {repeated[0]:g} rad/s twice "
                         "(the steady state is followed from one frequency to the next)")
    settle = check_int("settle", settle, 0, 100_000)
    samples = check_int("samples", samples, 4, 4096)
    start = time.perf_counter()
    phase = check_real("phase", phase)
    flow, _ = sweep_flow(vehicle, y01, y02, omegas, (0.0, -phase), options=options)
    lin = linear_response(vehicle, omegas, y01, y02, phase)
    d_omega = float(np.median(np.diff(omegas))) if omegas.size > 1 else 0.01 * float(omegas[0])
    tracers: dict[int, BranchTracer] = {}

    def tracer(n: int) -> BranchTracer:
        if n not in tracers:
            tracers[n] = BranchTracer(flow, vehicle, y01, y02, n, d_omega, options, phase)
        return tracers[n]

    linear_grazings = grazing_omegas(vehicle, y01, y02, omegas, phase)
    first_lift = _first_lift(vehicle, y01, y02, omegas, phase, linear_grazings)
    found: list[Bifurcation] = [Bifurcation("grazing", w, 1, complex(math.nan, math.nan), gain=not rising,
                                            wheel=wheel)
                                for w, wheel, rising in linear_grazings]
    # The period-1 branch runs in a thread of its own (the kernel releases the
    # GIL); the attractor below waits for it only where it uses its orbits.
    tracer1 = BranchTracer(flow, vehicle, y01, y02, 1, d_omega, options, phase)
    branch = _PeriodOneBranch(tracer1, omegas, list(found))
    with ThreadPoolExecutor(max_workers=1) as pool:
        running = pool.submit(branch.run)
        rows, jumps = _follow_attractor(omegas, branch, tracer, found, settle, samples, first_lift)
        running.result()
    for item in branch.found:
        _add(found, item)
    bifurcations = tuple(sorted(found, key=lambda b: b.omega))
    return _assemble(vehicle, y01, y02, omegas, lin.amplitude, rows, jumps, branch.orbits, bifurcations,
                     start, first_lift if math.isfinite(first_lift) else None)


def _follow_attractor(omegas, branch, tracer, found, settle, samples,
                      first_lift: float) -> tuple[list, list[bool]]:
    """The attractor of an upward sweep at each frequency (an orbit, or an :class:`Attractor`).

    Below ``first_lift`` (the steady onset) it is the linear steady state, in
    closed form.  Also where its periodic orbit ended (a fold, or a bend
    Newton could not pass -- not a doubling) and the motion had to settle
    on another attractor.
    """
    rows: list = []
    jumps: list[bool] = []
    att: PeriodicOrbit | None = None  # the attractor's orbit at the previous frequency, if periodic
    att_hist: list[tuple[float, NDArray]] = []
    state: NDArray | None = None  # the motion's state at the previous frequency
    hint: int | None = None
    for i, w in enumerate(map(float, omegas)):
        orbit1 = branch.at(i)
        attractor = None
        ended = False  # the previous periodic attractor has no stable continuation here, and not by a flip
        if w < first_lift and orbit1 is not None and not orbit1.lifts_off and orbit1.stable:
            attractor = orbit1  # the branch's closed form: the linear steady state
        elif w < first_lift and (contact := tracer(1).contact(w)) is not None:
            attractor = contact  # (the branch is on another sheet here)
        elif att is None and state is None:
            attractor = orbit1 if orbit1 is not None and orbit1.stable else None
        elif att is not None and att.period == 1 and orbit1 is not None and orbit1.stable and \
                tracer(1).same_sheet(att_hist, orbit1):
            attractor = orbit1
        elif att is not None and att.period == 1 and i > 0 and att is branch.at(i - 1) and \
                branch.step_failed(i):
            ended = True  # the branch's own continuation from this very orbit just failed here
        elif att is not None:
            cand = tracer(att.period).step(w, att_hist)
            if cand is not None and not cand.stable:
                # An unstable orbit of the same period may be another sheet that a long step landed
                # on while the attractor continues: eight short steps follow the attractor's own.
                fine = tracer(att.period).step(w, att_hist, splits=(8,))
                cand = fine if fine is not None and fine.stable else cand
            if cand is not None and cand.stable:
                if cand.period < att.period:
                    _locate_regained(tracer, found, att_hist[-1][0], cand)
                attractor = cand
            elif cand is not None:
                _add(found, tracer(att.period).locate(att, cand))
                ended = cand.instability != "flip"
            else:
                ended = True
        if attractor is not None:
            if att is None or attractor.period != att.period:
                att_hist = []
            att_hist.append((w, attractor.state))
            rows.append(attractor)
            jumps.append(False)
            att, state, hint = attractor, attractor.state, attractor.period
            continue
        # At the first frequency, off any stable orbit: from the linear steady state, as periodic_orbit
        # starts.  Not from the unstable period-1 orbit: the motion would stay on it for longer than it
        # settles, its exponent positive -- a false "chaotic" (Table 1 at 45 rad/s: period 2).
        z = state if state is not None else _linear_start(tracer(1), w)
        motion = classify_attractor(tracer(1).shooter(w), z, settle, samples, hint)
        state, hint = motion.final, motion.period
        before = (att.period, att_hist[-1][0]) if att is not None and att_hist else None
        att, att_hist = None, []
        if motion.period is not None:
            att = tracer(motion.period).solve(w, motion.orbit[0])
            if att is not None and att.stable and before is not None and att.period < before[0]:
                _locate_regained(tracer, found, before[1], att)
            if att is not None and att.stable:
                att_hist = [(w, att.state)]
                state = att.state  # continue from the orbit, not from samples still on their way to it
                rows.append(att)
                jumps.append(ended)
                continue
            att = None
        rows.append(motion)
        jumps.append(ended)
    return rows, jumps


def _locate_regained(tracer, found: list[Bifurcation], w_before: float, orbit: PeriodicOrbit) -> None:
    """The attractor's least period fell between ``w_before`` and ``orbit`` (period 4 collapsing onto
    period 2): the shorter orbit became stable on the way, by a reverse doubling (or another stability
    change) that is located on its own branch, continued back to ``w_before``."""
    back = tracer(orbit.period).step(w_before, [(orbit.road.omega, orbit.state)])
    if back is not None and not back.stable:
        _add(found, tracer(orbit.period).locate(back, orbit))


def _linear_start(tracer: BranchTracer, w: float) -> NDArray[np.float64]:
    """The linear steady state at ``w`` (both wheels down), or rest if it is unbounded there."""
    try:
        return linear_steady_state(tracer.flow.systems, w)
    except ValueError:
        return np.zeros(8)


def _add(found: list[Bifurcation], item: Bifurcation | None) -> None:
    """Record a located bifurcation once (the branch and the attractor may both meet it)."""
    if item is None:
        return
    for b in found:
        if (b.kind == item.kind and b.period == item.period and b.wheel == item.wheel
                and abs(b.omega - item.omega) < 1e-6):
            return
    found.append(item)


class _PeriodOneBranch:
    """The period-1 branch over the grid: natural continuation, pseudo-arclength past obstacles.

    :meth:`run` (in a thread) fills :meth:`at` frequency by frequency.
    """

    def __init__(self, tracer: BranchTracer, omegas: NDArray[np.float64], linear: list[Bifurcation]):
        self.tracer, self.omegas = tracer, omegas
        self.linear = linear  # the grazings of the linear steady state (exact where it is the orbit)
        self.omega_min, self.omega_max = float(omegas[0]), float(omegas[-1])
        self.found: list[Bifurcation] = []
        self.orbits: list[PeriodicOrbit] = []
        self.history: list[tuple[float, NDArray]] = []
        self.alive = True
        self._step_failed: set[int] = set()
        self._at: list[PeriodicOrbit | None] = []
        self._error: BaseException | None = None
        self._ready = threading.Condition()

    def run(self) -> None:
        """Advance over every grid frequency, publishing each result as it comes."""
        try:
            for w in map(float, self.omegas):
                orbit = self.advance(w)
                with self._ready:
                    self._at.append(orbit)
                    self._ready.notify_all()
        except BaseException as exc:  # re-raised in the waiting thread
            with self._ready:
                self._error = exc
                self._ready.notify_all()
            raise

    def at(self, i: int) -> PeriodicOrbit | None:
        """The branch's orbit at grid point ``i`` (waits for :meth:`run` to get there)."""
        with self._ready:
            self._ready.wait_for(lambda: len(self._at) > i or self._error is not None)
            if self._error is not None:
                raise RuntimeError("the period-1 continuation failed") from self._error
            return self._at[i]

    def step_failed(self, i: int) -> bool:
        """Whether natural continuation from grid point ``i - 1`` failed at ``i`` (a fold, or a bend)."""
        self.at(i)
        return i in self._step_failed

    def _coarse(self, w: float) -> bool:
        """Skip this grid point: deep in an unstable stretch every COARSE-th point draws the branch."""
        if not self.orbits or self.orbits[-1].stable:
            return False
        if float(np.abs(self.orbits[-1].multipliers).max()) < COARSE_ABOVE:
            return False
        i = int(np.searchsorted(self.omegas, w))
        return i % COARSE != 0 and i != self.omegas.size - 1

    def _append(self, orbit: PeriodicOrbit, across_fold: bool = False) -> None:
        # Across a fold the stability change is the fold itself (a multiplier through +1).
        if self.orbits and self.orbits[-1].stable != orbit.stable and not across_fold:
            _add(self.found, self.tracer.locate(self.orbits[-1], orbit))
        if self.orbits and not across_fold:
            self._grazings(self.orbits[-1], orbit)
        self.orbits.append(orbit)

    def _grazings(self, a: PeriodicOrbit, b: PeriodicOrbit) -> None:
        """A tyre that starts or stops lifting between two neighbouring orbits: its grazing, located.

        Where the linear steady state grazes with the other tyre loaded, the
        closed-form root (:func:`grazing_omegas`, in ``found`` from the start)
        is the grazing itself; any other is located on the branch.
        """
        lo, hi = sorted((a.road.omega, b.road.omega))
        for i in range(2):
            if (a.airborne[i] > 0.0) == (b.airborne[i] > 0.0):
                continue
            if any(f.kind == "grazing" and f.wheel == i + 1 and lo <= f.omega <= hi for f in self.linear):
                continue
            _add(self.found, self.tracer.locate_grazing(a, b, i))

    def _first_tries(self, w: float) -> PeriodicOrbit | None:
        """The orbit without continuation: in closed form until a wheel first lifts off, or
        by Newton from the linear steady state when the branch has no history yet."""
        if not self.orbits or not self.orbits[-1].lifts_off:
            # (Also back in contact after a band of lift-off: the branch is the linear steady state
            # again, the only period-1 orbit without lift-off.  Its closed form is exact; Newton would
            # leave a residual next to a lightly damped mode.)
            orbit = self.tracer.contact(w)
            if orbit is not None:
                return orbit
        if self.history:
            return None
        try:
            return self.tracer.solve(w, linear_steady_state(self.tracer.flow.systems, w))
        except ValueError:
            return None

    def advance(self, w: float) -> PeriodicOrbit | None:
        """The branch's orbit at grid frequency ``w`` (None where the branch is elsewhere or lost)."""
        if not self.alive:
            return None
        orbit = self._first_tries(w)
        if orbit is None and self.history and self._coarse(w):
            return None
        if orbit is None and self.history:
            orbit = self.tracer.step(w, self.history)
            if orbit is None:
                self._step_failed.add(len(self._at))
            elif not orbit.lifts_off:
                orbit = self.tracer.contact(w) or orbit  # Newton's orbit is the linear one: exactly
        if orbit is not None:
            self._append(orbit)
            self.history.append((w, orbit.state))
            return orbit
        if not self.history:
            self.alive = False
            return None
        w0, z0 = self.history[-1]
        visited, across, folds, past = self.tracer.arclength(z0, w0, w, self.omega_min, self.omega_max)
        for k, orbit in enumerate(visited):
            self._append(orbit, across_fold=k in across)
        for fold in folds:
            _add(self.found, fold)
        self.alive = past
        if past:
            self.history = [(o.road.omega, o.state) for o in visited[-2:]]
        return None


def _jumps(ended: list[bool], amplitude: NDArray, period: NDArray) -> NDArray[np.bool_]:
    """Where the response jumps: the attractor's orbit ended and the body or wheel amplitude changes
    by more than 10 % and three times as much as over the grid step before.

    An orbit that ends in a reverse doubling merges continuously into its
    half-period partner, and one born in a doubling grows steeply but
    continuously: neither is a jump.  (Roll is left out: it is often tiny.)
    """
    out = np.zeros(len(ended), dtype=bool)
    heave = amplitude[:, [0, 2, 3]]
    for i in range(2, len(ended)):
        if ended[i] and period[i] > 0 and period[i - 1] > 0:
            scale = np.maximum(np.abs(heave[i - 1]), 1e-12)
            change = np.max(np.abs(heave[i] - heave[i - 1]) / scale)
            before = np.max(np.abs(heave[i - 1] - heave[i - 2]) / scale) if period[i - 2] > 0 else 0.0
            out[i] = bool(change > 0.1 and change > 3.0 * before)
    return out


def _assemble(vehicle, y01, y02, omegas, linear, rows, jumps, branch_orbits, bifurcations,
              start, onset) -> SteadySweep:
    k = len(omegas)
    period = np.zeros(k, np.int64)
    amplitude = np.full((k, 4), np.nan)
    airborne = np.full((k, 2), np.nan)
    lyapunov = np.full(k, np.nan)
    chaotic = np.zeros(k, bool)
    multipliers = np.full((k, 8), np.nan + 0j)
    state = np.full((k, 8), np.nan)
    peaks = []
    for i, att in enumerate(rows):
        if isinstance(att, PeriodicOrbit):
            state[i] = att.state
            period[i] = att.period
            amplitude[i] = att.amplitude
            airborne[i] = att.airborne
            multipliers[i] = att.multipliers
            growth = float(np.abs(att.multipliers).max())
            lyapunov[i] = math.log(growth) / (att.period * 2 * math.pi / omegas[i])
            peaks.append(att.period_peaks)
        else:
            period[i] = att.period or 0
            amplitude[i] = att.amplitude
            airborne[i] = att.airborne
            lyapunov[i] = att.lyapunov
            chaotic[i] = att.chaotic
            multipliers[i] = att.multipliers
            state[i] = att.orbit[0] if att.period and len(att.orbit) else att.final
            peaks.append(att.period_peaks)
    branch = Branch(
        period=1,
        omega=np.array([o.road.omega for o in branch_orbits], dtype=float),
        amplitude=np.array([o.amplitude for o in branch_orbits], dtype=float).reshape(-1, 4),
        stable=np.array([o.stable for o in branch_orbits], bool),
        max_multiplier=np.array([float(np.abs(o.multipliers).max()) for o in branch_orbits], dtype=float),
        lifts_off=np.array([o.lifts_off for o in branch_orbits], bool),
    )
    return SteadySweep(
        vehicle=vehicle, y01=y01, y02=y02, omega=omegas, linear=linear, period=period, stable=period > 0,
        amplitude=amplitude, period_peaks=tuple(peaks), airborne=airborne, lyapunov=lyapunov, chaotic=chaotic,
        multipliers=multipliers, state=state, branch=branch, bifurcations=bifurcations,
        jump=_jumps(jumps, amplitude, period), compute_seconds=time.perf_counter() - start,
        steady_onset=onset,
    )

