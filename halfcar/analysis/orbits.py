"""Periodic orbits by shooting on the stroboscopic map, with their Floquet multipliers.

The stroboscopic (Poincare) map ``P: w(0) -> w(T)``, ``T = 2 pi / omega``, is
a composition of exact contact-mode flows.  The tyre force is continuous at
every switch, so the saltation matrix is the identity and the Jacobian
``DP^n`` is the exact product of the mode exponentials between the events
(carried by the kernel, :data:`halfcar._kernels.TANGENT_MATRIX`).  Newton on
``P^n(z) - z = 0`` with that Jacobian converges quadratically to a period-n
orbit; the eigenvalues of ``DP^n`` at the fixed point are its Floquet
multipliers.

:class:`Shooter` is the engine (one vehicle, road and frequency);
:func:`periodic_orbit` the public entry point, which also finds the period
when it is not given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from .. import _kernels
from ..flow import ExactFlow, RunResult, build_flow, check_state, single_threaded_blas
from ..params import Road, VehicleParams, check_int, check_real
from ..solver import DEFAULT_OPTIONS, BudgetError, SolverOptions, check_inputs, linear_steady_state

__all__ = [
    "MAX_PERIOD",
    "RESIDUAL_TOL",
    "ContactModes",
    "PeriodicOrbit",
    "Shooter",
    "classify_multipliers",
    "contact_orbit",
    "find_attractor",
    "not_found",
    "periodic_orbit",
    "repetition_defects",
    "shooter_for",
]

#: Longest period searched for, in road periods.
MAX_PERIOD = 16
#: Newton stops when ``|P^n(z) - z|`` is below this, in every component [m, rad, m/s, rad/s].
RESIDUAL_TOL = 1e-10
#: Multipliers within this of the unit circle count as on it (no decision on stability).
UNIT_TOL = 1e-9
#: Stroboscopic samples whose period-n defect (relative to their spread) is below this may be period n.
REPEAT_TOL = 0.5
#: Most candidate periods Newton is tried on when the period is not given.
MAX_CANDIDATES = 6
#: What the compiled Newton's status codes mean.
_NEWTON_MESSAGES = (
    "converged in {it} Newton iterations",
    "event budget exceeded",
    "the monodromy has a multiplier at 1: Newton cannot step",
    "Newton stalled (no step reduces the residual)",
    "no convergence in {it} Newton iterations (residual {res:.1e})",
)
_EYE = np.eye(8)
_NO_EVENTS = np.empty(0)
_NO_WHEELS = np.empty(0, np.int64)
_NO_STATES = np.empty((0, 8))


def classify_multipliers(multipliers: NDArray[np.complex128]) -> str | None:
    """How an orbit is unstable: ``"flip"`` (a real multiplier beyond -1), ``"fold"``
    (a real one beyond +1), ``"torus"`` (a complex pair outside the unit circle), or
    None when every multiplier is inside.

    The dominant (largest-modulus) multiplier decides.
    """
    mu = multipliers[np.argmax(np.abs(multipliers))]
    if abs(mu) <= 1.0 + UNIT_TOL:
        return None
    if abs(mu.imag) > 1e-9 * abs(mu):
        return "torus"
    return "flip" if mu.real < 0 else "fold"


@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic orbit of the half-car on a harmonic road (or the report that none was found).

    Attributes
    ----------
    vehicle : VehicleParams
    road : Road
    road_phase : float
        road phase at t = 0 [rad]; the orbit is sampled at ``t = k n T``.
    period : int or None
        the orbit's (least) period in road periods ``T = 2 pi / omega``;
        None when no periodic orbit was found.
    state : ndarray, shape (8,)
        ``[x, phi, x1, x2, x_dot, phi_dot, x1_dot, x2_dot]`` at t = 0 (mod nT)
        [m, rad, m/s, rad/s]; when none was found, the state of the settled
        motion at t = 0 (mod T) after ``settled_periods`` road periods (a
        start on the attractor, periodic or not), or the last Newton iterate.
    points : ndarray, shape (n, 8)
        the orbit's states at ``t = 0, T, ..., (n-1) T`` (its Poincare points).
    multipliers : ndarray of complex, shape (8,)
        Floquet multipliers (eigenvalues of the monodromy ``DP^n``), by
        decreasing modulus.
    stable : bool
        every multiplier inside the unit circle.
    instability : str or None
        ``"flip"`` (period doubling), ``"fold"`` or ``"torus"`` when unstable.
    amplitude : ndarray, shape (4,)
        peak ``|x|`` [m], ``|phi|`` [rad], ``|x1|``, ``|x2|`` [m] over the orbit.
    period_peaks : ndarray, shape (n, 4)
        the same peaks within each of the orbit's road periods.
    airborne : ndarray, shape (2,)
        fraction of the orbit each wheel spends in the air [-].
    extension : ndarray, shape (2,)
        largest tyre extension ``x_i - x_ri`` over the orbit [m]: tyre i
        stays on the road while it is below the static compression ``x_Ti``.
    n_events : int
        lift-offs and touch-downs per orbit.
    residual : float
        ``max |P^n(z) - z|`` at ``state`` [m, rad, m/s, rad/s].
    iterations : int
        Newton iterations taken.
    monodromy : ndarray, shape (8, 8)
        ``DP^n`` at ``state``.
    message : str
        how the orbit was found, or why none was.
    settled_periods : int
        road periods the motion settled for before ``state`` (0 when ``state``
        came from Newton alone).
    """

    vehicle: VehicleParams
    road: Road
    road_phase: float
    period: int | None
    state: NDArray[np.float64]
    points: NDArray[np.float64]
    multipliers: NDArray[np.complex128]
    stable: bool
    instability: str | None
    amplitude: NDArray[np.float64]
    period_peaks: NDArray[np.float64]
    airborne: NDArray[np.float64]
    extension: NDArray[np.float64]
    n_events: int
    residual: float
    iterations: int
    monodromy: NDArray[np.float64]
    message: str
    settled_periods: int = 0

    @property
    def found(self) -> bool:
        """Whether a periodic orbit was found."""
        return self.period is not None

    @property
    def lifts_off(self) -> bool:
        """Whether a wheel leaves the road on the orbit."""
        return self.n_events > 0


@dataclass(frozen=True)
class NewtonResult:
    """Outcome of Newton on ``P^n(z) = z``.

    Attributes
    ----------
    z : ndarray, shape (8,)
        the last iterate.
    run : RunResult
        the exact run of n periods from ``z`` (its monodromy, peaks, samples).
    residual : float
        ``max |P^n(z) - z|``.
    iterations : int
    converged : bool
    message : str
    """

    z: NDArray[np.float64]
    run: RunResult
    residual: float
    iterations: int
    converged: bool
    message: str


class Shooter:
    """The stroboscopic map of one vehicle, road and frequency, with its exact Jacobian.

    Parameters
    ----------
    flow : ExactFlow
        built for the road's amplitudes and phases (and steps fast enough for its frequency).
    vehicle : VehicleParams
        the vehicle ``flow`` is for.
    road : Road
        the road; its ``omega`` is the frequency of the map.
    road_phase : float
        road phase at t = 0 [rad] (as ``flow`` was built).
    options : SolverOptions
        event budget per run.
    """

    def __init__(self, flow: ExactFlow, vehicle: VehicleParams, road: Road, road_phase: float = 0.0,
                 options: SolverOptions = DEFAULT_OPTIONS):
        self.flow = flow
        self.vehicle = vehicle
        self.road = road
        self.road_phase = road_phase
        self.omega = float(road.omega)
        self.period = 2.0 * math.pi / self.omega
        self.level = flow.level_for(self.omega)
        self.options = options

    def _check(self, out: RunResult) -> RunResult:
        if out.status == _kernels.STATUS_EVENT_BUDGET:
            raise BudgetError(
                f"more than {self.options.max_events} lift-off/touch-down events: budget exceeded")
        return out

    def iterate(self, z: NDArray[np.float64], periods: int, *, tangent: int = _kernels.TANGENT_NONE,
                lyapunov_from: int = 0, tangent_init: NDArray | None = None,
                period_peaks: bool = False) -> RunResult:
        """Run ``periods`` road periods from ``z`` at t = 0, recording the state at every ``k T``.

        Peaks and airborne times are collected over the whole run (and per
        road period with ``period_peaks``).  The run releases the GIL.
        """
        stops = self.period * np.arange(1, periods + 1)
        return self._check(self.flow.run(
            self.omega, self.level, z, stops, t_window=0.0, record=True,
            max_events=self.options.max_events, tangent=tangent, lyapunov_from=lyapunov_from,
            tangent_init=tangent_init, stop_peaks=period_peaks,
        ))

    def newton(self, z0: NDArray[np.float64], n: int, *, tol: float = RESIDUAL_TOL,
               max_iter: int = 30, jacobian: NDArray[np.float64] | None = None) -> NewtonResult:
        """Newton on ``P^n(z) - z = 0`` from ``z0``, damped by halving when the residual grows.

        The whole iteration runs compiled (:func:`halfcar._kernels.shoot`);
        the result carries the exact run of ``n`` periods from the last iterate.
        ``jacobian``, a monodromy close to the answer's (a neighbour's in a
        continuation), lets the first steps skip the tangent dynamics; the
        monodromy returned is always the exact one at the result.
        """
        flow = self.flow
        z = np.empty(8)
        rec_w = np.empty((n + 1, 8))
        rec_mode = np.empty(n + 1, np.int64)
        tan = np.empty((8, 8))
        peaks = np.empty(6)
        stop_peaks = np.empty((n, 4))
        air = np.empty(2)
        out = np.empty(6)
        # Plain scalars and C-ordered arrays: numba compiles the kernel once per argument type and layout
        # (a neighbour's monodromy may come as a view in another layout).
        guess = _EYE if jacobian is None else np.ascontiguousarray(jacobian, dtype=float)
        _kernels.shoot(flow.kind, float(self.omega), flow.systems.A, flow.forcing, flow.systems.b_const,
                       flow.E, flow.cE, int(self.level), float(flow.steps[self.level]), flow.nt, flow.apow,
                       flow.road, flow.breaks, flow.ub, flow.x_T, np.ascontiguousarray(z0, dtype=float),
                       int(n), float(self.period), float(tol), int(max_iter), int(self.options.max_events),
                       guess, jacobian is not None, z, rec_w, rec_mode, tan, peaks, stop_peaks, air, out)
        code, it, res = int(out[0]), int(out[1]), float(out[2])
        run = RunResult(
            states=rec_w, modes=rec_mode, event_t=_NO_EVENTS, event_wheel=_NO_WHEELS, event_kind=_NO_WHEELS,
            event_states=_NO_STATES, tangent=tan, lyapunov_sum=(0.0, 0.0), peaks=peaks[:4],
            extension=peaks[4:],
            stop_peaks=stop_peaks, airborne=air, status=_kernels.STATUS_EVENT_BUDGET if code == 1 else 0,
            n_steps=int(out[4]), n_events=int(out[3]),
        )
        self._check(run)
        return NewtonResult(z, run, res, it, code == 0, _NEWTON_MESSAGES[code].format(it=it, res=res))

    def orbit(self, result: NewtonResult, n: int, message: str | None = None) -> PeriodicOrbit:
        """The :class:`PeriodicOrbit` of a converged Newton result (least period, multipliers, peaks)."""
        out = result.run
        points = np.vstack((result.z[None], out.states[1:n]))
        least = n
        for d in range(1, n):
            if n % d == 0 and np.abs(out.states[d] - result.z).max() <= 1e3 * RESIDUAL_TOL:
                least = d
                break
        if least < n:  # the same orbit, sampled more often than needed
            result = self.newton(result.z, least)
            out = result.run
            points = points[:least]
        mu = np.linalg.eigvals(out.tangent)
        mu = mu[np.argsort(-np.abs(mu), kind="stable")]
        stable = bool(np.abs(mu).max() < 1.0 - UNIT_TOL)
        return PeriodicOrbit(
            vehicle=self.vehicle, road=self.road, road_phase=self.road_phase, period=least,
            state=result.z.copy(),
            points=points, multipliers=mu, stable=stable, instability=classify_multipliers(mu),
            amplitude=out.peaks.copy(), period_peaks=out.stop_peaks[:least].copy(),
            airborne=out.airborne / (least * self.period), extension=out.extension.copy(),
            n_events=out.n_events, residual=result.residual, iterations=result.iterations,
            monodromy=out.tangent.copy(), message=message or result.message,
        )


class ContactModes:
    """The eigen-decomposition ``A_0 = V diag(lambda) V^-1`` of the both-wheels-down system.

    Gives the exact contact monodromy ``exp(A_0 T) = V diag(exp(lambda T)) V^-1`` for any
    ``T`` in microseconds (``scipy.linalg.expm`` needs milliseconds for the stiff tyre modes
    over a long period); falls back to ``expm`` where ``V`` is ill-conditioned.
    """

    def __init__(self, A0: NDArray[np.float64]):
        self.A0 = A0
        self.eigenvalues, self.V = np.linalg.eig(A0)
        self.diagonalizable = bool(np.linalg.cond(self.V) < 1e8)
        self.V_inv = np.linalg.inv(self.V) if self.diagonalizable else None

    def monodromy(self, period: float) -> tuple[NDArray[np.float64], NDArray[np.complex128]]:
        """``exp(A_0 T)`` and its eigenvalues (the multipliers), by decreasing modulus."""
        if self.diagonalizable:
            mu = np.exp(self.eigenvalues * period)
            M = ((self.V * mu) @ self.V_inv).real
        else:
            M = scipy.linalg.expm(self.A0 * period)
            mu = np.linalg.eigvals(M)
        return M, mu[np.argsort(-np.abs(mu), kind="stable")]


def contact_orbit(shooter: Shooter, modes: ContactModes | None = None) -> PeriodicOrbit | None:
    """The period-1 orbit in closed form where it keeps both wheels on the road, else None.

    With both tyres down the system is linear, so its steady state
    ``w(t) = Im(X exp(i omega t))`` *is* the period-1 orbit as long as no tyre
    extends to its static compression on it: ``|X_(2+i) - R_i| < x_Ti``, with
    ``R_i`` the complex road under wheel i.  Its monodromy is
    ``exp(A_0 T)`` and its peaks are ``|X_j|`` -- no shooting needed.
    ``modes`` (of ``shooter.flow.systems.A[0]``) saves the eigen-decomposition
    when many frequencies are asked.  Returns None where a wheel would lift
    off (or on an undamped resonance).
    """
    flow = shooter.flow
    systems = flow.systems
    lhs = 1j * shooter.omega * np.eye(8) - systems.A[0]
    if np.linalg.cond(lhs) > 1e13:
        return None
    X = np.linalg.solve(lhs, systems.b_sin[0] + 1j * systems.b_cos[0])
    road = systems.road[:, 0] + 1j * systems.road[:, 1]
    if np.any(np.abs(X[2:4] - road) >= flow.x_T * (1.0 - 1e-12)):
        return None
    monodromy, mu = (modes or ContactModes(systems.A[0])).monodromy(shooter.period)
    state = X.imag.copy()
    amplitude = np.abs(X[:4])
    return PeriodicOrbit(
        vehicle=shooter.vehicle, road=shooter.road, road_phase=shooter.road_phase, period=1, state=state,
        points=state[None].copy(), multipliers=mu, stable=bool(np.abs(mu).max() < 1.0 - UNIT_TOL),
        instability=classify_multipliers(mu), amplitude=amplitude, period_peaks=amplitude[None].copy(),
        airborne=np.zeros(2), extension=np.abs(X[2:4] - road), n_events=0, residual=0.0, iterations=0,
        monodromy=monodromy,
        message="closed form: the linear steady state (both tyres stay compressed)",
    )


def repetition_defects(samples: NDArray[np.float64], max_period: int = MAX_PERIOD) -> NDArray[np.float64]:
    """``d_n = max_k |z_(k+n) - z_k|`` over the last samples, for n = 1..max_period.

    Scaled by the spread of the samples, so that ``d_n`` near 0 says the
    samples repeat with period n.  Shape (max_period,); inf where there are
    too few samples.
    """
    spread = np.ptp(samples, axis=0)
    scale = np.maximum(spread, 1e-12 * max(1.0, float(np.abs(samples).max())))
    defects = np.full(max_period, np.inf)
    for n in range(1, max_period + 1):
        if samples.shape[0] < 2 * n + 1:
            break
        tail = samples[-(2 * n + 1):]
        defects[n - 1] = float(np.max(np.abs(tail[n:] - tail[:-n]) / scale))
    return defects


def shooter_for(vehicle: VehicleParams, road: Road, road_phase: float = 0.0,
                options: SolverOptions = DEFAULT_OPTIONS) -> Shooter:
    """A :class:`Shooter` with its own exact flow for ``vehicle`` on ``road``."""
    flow = build_flow(vehicle, road.y01, road.y02, phases=road.wheel_phases(road_phase),
                      omega_max=road.omega, steps_per_period=options.steps_per_period)
    return Shooter(flow, vehicle, road, road_phase, options)


def not_found(shooter: Shooter, z: NDArray[np.float64], residual: float, iterations: int,
              message: str, settled_periods: int = 0) -> PeriodicOrbit:
    """The :class:`PeriodicOrbit` that reports no orbit found, and why."""
    nan4 = np.full(4, np.nan)
    return PeriodicOrbit(
        vehicle=shooter.vehicle, road=shooter.road, road_phase=shooter.road_phase, period=None,
        state=np.asarray(z, float).copy(),
        points=np.empty((0, 8)), multipliers=np.full(8, np.nan + 0j), stable=False, instability=None,
        amplitude=nan4, period_peaks=np.empty((0, 4)), airborne=np.full(2, np.nan),
        extension=np.full(2, np.nan), n_events=0,
        residual=float(residual),
        iterations=iterations, monodromy=np.full((8, 8), np.nan), message=message,
        settled_periods=settled_periods,
    )


@single_threaded_blas
def periodic_orbit(
    vehicle: VehicleParams,
    road: Road,
    period: int | None = None,
    *,
    initial: ArrayLike | None = None,
    road_phase: float = 0.0,
    settle: int = 200,
    max_period: int = MAX_PERIOD,
    tol: float = RESIDUAL_TOL,
    options: SolverOptions = DEFAULT_OPTIONS,
) -> PeriodicOrbit:
    """A periodic orbit of the half-car on a harmonic road, by shooting with the exact monodromy.

    Parameters
    ----------
    vehicle : VehicleParams
    road : Road
    period : int, optional
        the period to look for, in road periods (1..64).  Without it the
        period is found: the motion settles for ``settle`` road periods from
        ``initial``, then n = 1..``max_period`` are tried in turn (candidates
        whose stroboscopic samples repeat first), and the first *stable*
        orbit Newton converges to is returned -- the attractor the motion
        settles on.
    initial : array_like, shape (8,), optional
        start of the search [m, rad, m/s, rad/s]; default the linear steady
        state (both wheels down), which is the orbit itself below lift-off.
    road_phase : float
        road phase at t = 0 [rad].
    settle : int
        road periods to settle before looking for the period (0..100000).
    max_period : int
        longest period tried (1..64).
    tol : float
        Newton stops at ``max |P^n(z) - z| <= tol`` [m, rad, m/s, rad/s].
    options : SolverOptions
        detection resolution and event budget.

    Returns
    -------
    PeriodicOrbit
        with ``period = None`` and a ``message`` saying why when no periodic
        orbit is found (not an exception).

    Raises
    ------
    ValueError
        bad arguments; :class:`~halfcar.solver.BudgetError` when a run
        exceeds the event budget.
    """
    check_inputs(vehicle, options, road)
    max_period = check_int("max_period", max_period, 1, 64)
    if period is not None:
        period = check_int("period", period, 1, 64)
    settle = check_int("settle", settle, 0, 100_000)
    tol = check_real("tol", tol, (0.0, False, 1e-3, True, "m"))
    road_phase = check_real("road_phase", road_phase, (-1e6, True, 1e6, True, "rad"))
    shooter = shooter_for(vehicle, road, road_phase, options)
    if initial is None:
        try:
            z0 = linear_steady_state(shooter.flow.systems, road.omega)
        except ValueError as exc:
            return not_found(shooter, np.zeros(8), math.inf, 0, str(exc))
    else:
        z0 = check_state(initial)

    if period is not None:
        result = shooter.newton(z0, period, tol=tol)
        if not result.converged and settle > 0:
            start = shooter.iterate(z0, settle).final
            result = shooter.newton(start, period, tol=tol)
        if not result.converged:
            return not_found(shooter, result.z, result.residual, result.iterations,
                             f"no period-{period} orbit found: {result.message}")
        return shooter.orbit(result, period)
    return find_attractor(shooter, z0, settle=settle, max_period=max_period, tol=tol)


def find_attractor(shooter: Shooter, z0: NDArray[np.float64], *, settle: int, max_period: int = MAX_PERIOD,
                   samples: int | None = None, tol: float = RESIDUAL_TOL, first: int | None = None
                   ) -> PeriodicOrbit:
    """The stable periodic orbit the motion from ``z0`` settles on, or a report that there is none.

    Settle ``settle`` periods, record ``samples`` more (default ``2 max_period + 1``),
    rank the periods 1..max_period by how well the samples repeat, and try
    Newton from the last sample for each in that order (``first`` before all
    others); the first converged orbit that is stable is the attractor.
    """
    samples = 2 * max_period + 1 if samples is None else samples
    run = shooter.iterate(z0, settle + samples)
    tail = run.states[-samples:]
    defects = repetition_defects(tail, max_period)
    # Samples of a periodic attractor repeat (up to a decaying transient);
    # those of a chaotic one do not, and Newton is not tried there at all.
    # The least period first: the smallest n whose defect is near the best.
    best = float(np.min(defects))
    near = [n for n in range(1, max_period + 1) if defects[n - 1] <= max(10.0 * best, 1e-9)]
    rest = [int(n) + 1 for n in np.argsort(defects, kind="stable") if defects[n] < REPEAT_TOL]
    order = near[:1] + [n for n in rest if n not in near[:1]]
    if first is not None and 1 <= first <= max_period:
        order = [first] + [n for n in order if n != first]
    z_last = tail[-1]
    marginal: PeriodicOrbit | None = None  # an orbit found whose largest multiplier is on the unit circle
    for n in order[:MAX_CANDIDATES]:
        result = shooter.newton(z_last, n, tol=tol, max_iter=12)
        if not result.converged:
            continue
        orbit = shooter.orbit(result, n)
        if orbit.stable:
            return replace(orbit, message=f"period {orbit.period} found after {settle} settling periods; "
                                          f"{orbit.message}")
        if marginal is None and abs(float(np.abs(orbit.multipliers).max()) - 1.0) <= UNIT_TOL:
            marginal = orbit
    why = "(the motion is not periodic, or its period is longer)"
    if marginal is not None:
        why = (f"(the motion repeats with period {marginal.period}, but its largest multiplier, "
               f"{float(np.abs(marginal.multipliers).max()):.12f}, is within {UNIT_TOL:g} of 1: "
               "too lightly damped to call it stable)")
    return not_found(
        shooter, z_last, math.inf, 0,
        f"no stable periodic orbit of period 1..{max_period} after {settle} settling periods {why}",
        settled_periods=settle + samples - 1,
    )
