"""Exact piecewise-linear time integration with event-located lift-off.

Inside each contact mode the motion is linear, so it is propagated exactly
(matrix exponentials, see :mod:`halfcar._kernels`); a wheel leaves or
regains the road exactly where its tyre gap ``g_i = x_i - x_ri - x_Ti``
crosses zero, located to ``1e-12`` s.  The solver never integrates across a
switch, so no step-size control or tolerance is involved.

Public entry points: :func:`simulate` (one road, one time response) and
:func:`steady_peaks` (many frequencies, compiled, on every core).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from numbers import Integral

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _kernels
from .flow import ExactFlow, build_flow, check_state, dyadic_levels, single_threaded_blas
from .model import ModeSystems, fastest_rate, mode_systems, static_state
from .params import Road, VehicleParams, check_int, check_real, check_vehicle
from .roads import RoadProfile

__all__ = [
    "DEFAULT_OPTIONS",
    "INDICATOR_LEFT",
    "INDICATOR_RIGHT",
    "MAX_SAMPLES",
    "MAX_T_END",
    "BudgetError",
    "Event",
    "PeakResponse",
    "SolverOptions",
    "TimeResponse",
    "linear_steady_state",
    "simulate",
    "steady_peaks",
    "sweep_flow",
]

#: Indicator values of eqs. 11-12 while a wheel is in the air.
INDICATOR_LEFT = 0.05
INDICATOR_RIGHT = -0.05
#: Longest simulated duration accepted [s].
MAX_T_END = 10_000.0
#: Most output samples of one time response.
MAX_SAMPLES = 2_000_000
#: A static tyre compression no road reaches [m]: the tyres never leave it (``contact_only``).
_NO_LIFT = 1e3


def sweep_threads() -> int:
    """Threads of one :func:`steady_peaks` call: numba's ``NUMBA_NUM_THREADS`` (default: every core)."""
    return max(1, int(numba.config.NUMBA_NUM_THREADS))


#: The process-wide pool of :func:`_in_threads`: (pid, size, executor).
_pool: tuple[int, int, ThreadPoolExecutor] | None = None


def _in_threads(work: Callable[[NDArray[np.int64]], None], blocks: list[NDArray[np.int64]]) -> None:
    """``work(block)`` for every block, the first in this thread and the others in a process-wide pool.

    The kernel releases the GIL, so the blocks run at once.  A forked child
    (a gunicorn worker, a Dash background job, a Celery task) inherits the
    pool object but not its threads: it starts a pool of its own.
    """
    global _pool
    helpers = len(blocks) - 1
    if helpers and (_pool is None or _pool[0] != os.getpid() or _pool[1] < helpers):
        _pool = (os.getpid(), helpers, ThreadPoolExecutor(helpers, thread_name_prefix="halfcar-sweep"))
    others = [_pool[2].submit(work, block) for block in blocks[1:]] if helpers else []
    try:
        work(blocks[0])
    finally:
        for future in others:
            future.result()


@dataclass(frozen=True)
class DrivenProfile:
    """A road profile driven at a constant speed: the road input in time under each wheel.

    Attributes
    ----------
    profile : RoadProfile
    speed : float
        vehicle speed [km/h].
    """

    profile: RoadProfile
    speed: float

    @property
    def metres_per_second(self) -> float:
        """The speed in m/s."""
        return self.speed / 3.6

    @property
    def duration(self) -> float:
        """Time to drive the whole profile [s]."""
        return self.profile.length / self.metres_per_second

    def at(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        """Road under the left and right wheel at times ``t`` [s] (first-order hold), shape (n, 2)."""
        x = np.asarray(t, dtype=float) * self.metres_per_second
        p = self.profile
        return np.column_stack([np.interp(x, p.distance, p.left), np.interp(x, p.distance, p.right)])


class BudgetError(ValueError):
    """A request that would exceed the documented work budget (steps, events)."""


@dataclass(frozen=True)
class SolverOptions:
    """Numerical settings of the exact solver.

    Parameters
    ----------
    steps_per_period : int
        steps per shortest period (of the road and of the fastest mode); sets
        how finely lift-off is *detected*, not the accuracy, which is exact.
        At least 6.
    max_steps : int
        budget of steps for one time response.
    max_sweep_steps : int
        budget of steps for one batched frequency sweep (all frequencies).
    max_events : int
        budget of lift-off/touch-down events for one time response.
    """

    steps_per_period: int = 8
    max_steps: int = 5_000_000
    max_sweep_steps: int = 50_000_000
    max_events: int = 1_000_000

    def __post_init__(self) -> None:
        for name in ("steps_per_period", "max_steps", "max_sweep_steps", "max_events"):
            value = getattr(self, name)
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, Integral) or value < 1:
                raise ValueError(f"`{name}` must be a positive integer, got {value!r}")
            object.__setattr__(self, name, int(value))
        if self.steps_per_period < 6:
            raise ValueError(f"`steps_per_period` must be >= 6, got {self.steps_per_period!r}")


DEFAULT_OPTIONS = SolverOptions()


def check_inputs(vehicle: object, options: object, *roads: object) -> None:
    """A ValueError unless ``vehicle``, ``options`` and every road given are what the solver takes."""
    check_vehicle(vehicle)
    for road in roads:
        if not isinstance(road, Road):
            raise ValueError(f"`road` must be a Road, got {type(road).__name__}")
    if not isinstance(options, SolverOptions):
        raise ValueError(f"`options` must be a SolverOptions, got {type(options).__name__}")


@dataclass(frozen=True)
class Event:
    """One contact switch.

    Attributes
    ----------
    t : float
        time of the switch [s].
    wheel : int
        1 for the left wheel, 2 for the right wheel.
    kind : str
        ``"lift-off"`` or ``"touch-down"``.
    """

    t: float
    wheel: int
    kind: str


@dataclass(frozen=True)
class TimeResponse:
    """Time response of the half-car on a harmonic road.

    Attributes
    ----------
    t : ndarray, shape (n,)
        sample times, equally spaced on [0, t_end] [s].
    q : ndarray, shape (n, 4)
        ``x`` [m], ``phi`` [rad], ``x1``, ``x2`` [m] from static equilibrium.
    q_dot : ndarray, shape (n, 4)
        their rates [m/s, rad/s].
    xr : ndarray, shape (n, 2)
        road under the left and right wheel [m].
    airborne : ndarray of bool, shape (n, 2)
        whether each wheel is in the air at each sample.
    events : tuple of Event
        every lift-off and touch-down, in time order.
    event_states : ndarray, shape (n_events, 8)
        ``[q, q_dot]`` at each event, so that the switch can be checked:
        the tyre gap ``x_i - x_ri - x_Ti`` is zero there.
    n_steps : int
        exact propagation steps taken (including partial steps at events).
    vehicle : VehicleParams
    road : Road or DrivenProfile
        the harmonic road, or a road profile driven at a speed (:func:`halfcar.drive.drive`).
    initial : str
        how the run started: ``"rest"``, ``"steady"`` (linear steady orbit) or
        ``"state"`` (a given state, ``q[0], q_dot[0]``).
    road_phase : float
        road phase at t = 0 [rad].
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    q_dot: NDArray[np.float64]
    xr: NDArray[np.float64]
    airborne: NDArray[np.bool_]
    events: tuple[Event, ...]
    event_states: NDArray[np.float64]
    n_steps: int
    vehicle: VehicleParams
    road: Road | DrivenProfile
    initial: str = "rest"
    road_phase: float = 0.0

    @property
    def n_events(self) -> int:
        """Number of contact switches."""
        return len(self.events)

    @property
    def indicators(self) -> NDArray[np.float64]:
        """Indicators ``I1 in {0, 0.05}``, ``I2 in {0, -0.05}`` (eqs. 11-12), shape (n, 2)."""
        return np.where(self.airborne, np.array([INDICATOR_LEFT, INDICATOR_RIGHT]), 0.0)

    def lift_offs(self, wheel: int) -> int:
        """Number of lift-offs of ``wheel`` (1 = left, 2 = right)."""
        wheel = check_int("wheel", wheel, 1, 2)
        return sum(1 for ev in self.events if ev.wheel == wheel and ev.kind == "lift-off")

    def airborne_intervals(self, wheel: int) -> list[tuple[float, float]]:
        """``[(lift-off, touch-down), ...]`` of ``wheel`` (1 or 2) from the located events [s].

        A wheel in the air at t = 0 (a run started on an orbit, or from a
        given state) is airborne from 0 to its first touch-down; an interval
        still open at the end closes at ``t_end``.
        """
        wheel = check_int("wheel", wheel, 1, 2)
        intervals: list[tuple[float, float]] = []
        since = 0.0 if self.airborne[0, wheel - 1] else None
        for ev in self.events:
            if ev.wheel != wheel:
                continue
            if ev.kind == "lift-off":
                since = ev.t
            elif since is not None:
                intervals.append((since, ev.t))
                since = None
        if since is not None:
            intervals.append((since, float(self.t[-1])))
        return intervals

    def airborne_fraction(self, wheel: int, t_from: float = 0.0) -> float:
        """Fraction of ``[t_from, t_end]`` that ``wheel`` (1 or 2) spends in the air, from the events."""
        t_end = float(self.t[-1])
        if not 0.0 <= t_from < t_end:
            raise ValueError(f"`t_from` must be in [0, {t_end:g}) [s], got {t_from!r}")
        total = sum(max(0.0, off - max(on, t_from)) for on, off in self.airborne_intervals(wheel))
        return total / (t_end - t_from)

    def columns(self) -> dict[str, NDArray[np.float64]]:
        """Columns ``t, x, phi, x1, x2, x_dot, phi_dot, x1_dot, x2_dot, xr1, xr2, I1, I2``."""
        ind = self.indicators
        cols = {"t": self.t}
        for i, name in enumerate(("x", "phi", "x1", "x2")):
            cols[name] = self.q[:, i]
        for i, name in enumerate(("x_dot", "phi_dot", "x1_dot", "x2_dot")):
            cols[name] = self.q_dot[:, i]
        cols["xr1"] = self.xr[:, 0]
        cols["xr2"] = self.xr[:, 1]
        cols["I1"] = ind[:, 0]
        cols["I2"] = ind[:, 1]
        return cols


@dataclass(frozen=True)
class PeakResponse:
    """Steady-window statistics of many time responses (one per frequency).

    Attributes
    ----------
    omega : ndarray, shape (n,)
        road frequencies [rad/s].
    t_end : ndarray, shape (n,)
        simulated duration per frequency [s]; statistics over [t_end/2, t_end].
    peaks : ndarray, shape (n, 4)
        max |x| [m], |phi| [rad], |x1|, |x2| [m] over the window.
    extension : ndarray, shape (n, 2)
        max tyre extension ``x_i - x_ri`` over the window [m].
    airborne : ndarray, shape (n, 2)
        fraction of the window each wheel spends in the air [-].
    n_events : ndarray of int, shape (n,)
        contact switches over the whole run.
    n_steps : ndarray of int, shape (n,)
        propagation steps per run.
    """

    omega: NDArray[np.float64]
    t_end: NDArray[np.float64]
    peaks: NDArray[np.float64]
    extension: NDArray[np.float64]
    airborne: NDArray[np.float64]
    n_events: NDArray[np.int64]
    n_steps: NDArray[np.int64]


def linear_steady_state(systems: ModeSystems, omega: float) -> NDArray[np.float64]:
    """State at t = 0 of the steady orbit with both wheels on the road (no lift-off assumed).

    ``w(t) = Im(X exp(i omega t))`` with ``(i omega I - A) X = b_sin + i b_cos``.

    Raises
    ------
    ValueError
        if ``omega`` is on an undamped natural frequency (no bounded steady state).
    """
    lhs = 1j * omega * np.eye(8) - systems.A[0]
    rhs = systems.b_sin[0] + 1j * systems.b_cos[0]
    if np.linalg.cond(lhs) > 1e13:
        raise ValueError(
            f"`omega` = {omega:.12g} rad/s is on an undamped natural frequency (`c` = 0): "
            "there is no bounded steady state to start on"
        )
    return np.linalg.solve(lhs, rhs).imag


def _rest(vehicle: VehicleParams, systems: ModeSystems) -> NDArray[np.float64]:
    """At rest in static equilibrium on the road as it stands at t = 0 (:func:`~halfcar.model.static_state`).

    The road at t = 0 is each wheel's ``c_i`` (``x_ri = s_i sin + c_i cos``):
    zero, and the state exactly zero, for the paper's in-phase road from
    phase 0; with a lag between the tracks one wheel's road starts above or
    below the other's, and a car started level would sit on a step.
    """
    return static_state(vehicle, *systems.road[:, 1])


def _initial_state(initial: str | ArrayLike, vehicle: VehicleParams, systems: ModeSystems,
                   omega: float) -> tuple[str, NDArray]:
    """The label and the state at t = 0 of a run's ``initial`` argument."""
    if isinstance(initial, str):
        if initial == "rest":
            return "rest", _rest(vehicle, systems)
        if initial == "steady":
            return "steady", linear_steady_state(systems, omega)
        raise ValueError(f"`initial` must be 'rest', 'steady' or 8 numbers, got {initial!r}")
    return "state", check_state(initial)


def _check_initial(initial: object) -> None:
    if isinstance(initial, str) and initial not in ("rest", "steady"):
        raise ValueError(f"`initial` must be 'rest', 'steady' or 8 numbers, got {initial!r}")


@single_threaded_blas
def simulate(
    vehicle: VehicleParams,
    road: Road,
    t_end: float = 5.0,
    samples: int = 2001,
    *,
    initial: str | ArrayLike = "rest",
    road_phase: float = 0.0,
    options: SolverOptions = DEFAULT_OPTIONS,
) -> TimeResponse:
    """Time response on the road ``x_r1 = y01 sin(omega t + psi)``, ``x_r2 = y02 sin(omega t + psi - phase)``.

    Parameters
    ----------
    vehicle : VehicleParams
    road : Road
    t_end : float
        simulated duration [s], in (0, 10000].
    samples : int
        number of output samples, equally spaced on [0, t_end], 2 or more.
    initial : {"rest", "steady"} or array_like, shape (8,)
        start from static equilibrium at rest on the road as it stands at
        t = 0 (``K q = F r(0)``; the zero state for the paper's in-phase
        road), on the linear
        steady-state orbit (all wheels down), or from the given state
        ``[x, phi, x1, x2, x_dot, phi_dot, x1_dot, x2_dot]`` [m, rad, m/s, rad/s]
        -- e.g. ``PeriodicOrbit.state`` to run on a computed orbit.  The
        contact mode at t = 0 follows from the tyre gaps.
    road_phase : float
        the road phase ``psi`` at t = 0 [rad].
    options : SolverOptions
        step and event budgets.

    Returns
    -------
    TimeResponse

    Raises
    ------
    ValueError
        bad ``t_end``, ``samples``, ``initial`` or ``road_phase``.
    BudgetError
        the run would exceed ``options.max_steps`` or ``options.max_events``.
    """
    check_inputs(vehicle, options, road)
    t_end = check_real("t_end", t_end, (0.0, False, MAX_T_END, True, "s"))
    samples = check_int("samples", samples, 2, MAX_SAMPLES)
    road_phase = check_real("road_phase", road_phase, (-1e6, True, 1e6, True, "rad"))
    _check_initial(initial)

    omega = road.omega
    spacing = t_end / (samples - 1)
    phases = road.wheel_phases(road_phase)
    systems = mode_systems(vehicle, road.y01, road.y02, *phases)
    rate = fastest_rate(systems)
    h_max = 2.0 * math.pi / (options.steps_per_period * max(rate, omega))
    substeps = max(1, math.ceil(spacing / h_max * (1.0 - 1e-12)))
    h = spacing / substeps
    n_steps = (samples - 1) * substeps
    if n_steps > options.max_steps:
        raise BudgetError(
            f"`t_end` = {t_end:g} s needs {n_steps} steps of {h:.3g} s at omega = {omega:g} rad/s "
            f"(the fastest mode of this car, {rate:.3g} rad/s, sets the step), over the budget of "
            f"{options.max_steps}"
        )
    flow = build_flow(vehicle, road.y01, road.y02, np.array([h]), phases=phases, omega_max=omega,
                      systems=systems)
    label, w_init = _initial_state(initial, vehicle, flow.systems, omega)
    stops = spacing * np.arange(1, samples)
    stops[-1] = t_end
    cap = min(options.max_events, 10 * n_steps + 16)
    out = flow.run(omega, 0, w_init, stops, record=True, events=cap, max_events=options.max_events)
    if out.status == _kernels.STATUS_EVENT_BUDGET:
        raise BudgetError(f"more than {options.max_events} lift-off/touch-down events: budget exceeded")
    t = np.concatenate(([0.0], stops))
    events = tuple(
        Event(float(te), int(wheel) + 1, "lift-off" if kind > 0 else "touch-down")
        for te, wheel, kind in zip(out.event_t, out.event_wheel, out.event_kind, strict=True)
    )
    road_sc = flow.road
    xr = np.outer(np.sin(omega * t), road_sc[:, 0]) + np.outer(np.cos(omega * t), road_sc[:, 1])
    airborne = np.column_stack(((out.modes & 1) != 0, (out.modes & 2) != 0))
    return TimeResponse(t=t, q=out.states[:, :4].copy(), q_dot=out.states[:, 4:].copy(), xr=xr,
                        airborne=airborne, events=events, event_states=out.event_states.copy(),
                        n_steps=out.n_steps, vehicle=vehicle, road=road, initial=label,
                        road_phase=road_phase)


def sweep_flow(vehicle: VehicleParams, y01: float, y02: float, omegas: NDArray[np.float64],
               phases: tuple[float, float] = (0.0, 0.0), options: SolverOptions = DEFAULT_OPTIONS
               ) -> tuple[ExactFlow, NDArray[np.int64]]:
    """One exact flow for every frequency of a sweep, and the step level of each.

    Steps are ``h_base / 2^level`` (:func:`halfcar.flow.dyadic_levels`), so
    the sweep needs a handful of exponentials whatever its length.
    """
    systems = mode_systems(vehicle, y01, y02, *phases)
    rate = fastest_rate(systems)
    steps, levels = dyadic_levels(rate, omegas, options.steps_per_period)
    flow = build_flow(vehicle, y01, y02, steps, phases=phases, omega_max=float(np.max(omegas)),
                      systems=systems)
    return flow, levels


@single_threaded_blas
def steady_peaks(
    vehicle: VehicleParams,
    y01: float,
    y02: float,
    omegas: NDArray[np.float64],
    t_end: NDArray[np.float64],
    *,
    initial: str = "rest",
    phase: float = 0.0,
    window_from: float = 0.5,
    contact_only: bool = False,
    serial: bool = False,
    options: SolverOptions = DEFAULT_OPTIONS,
) -> PeakResponse:
    """Peak |q| and airborne fractions over [window_from t_end, t_end] for many road frequencies.

    Compiled calls run every frequency, in parallel threads; per frequency the
    run is exactly :func:`simulate`'s (same propagation, same events).

    Parameters
    ----------
    vehicle : VehicleParams
    y01, y02 : float
        road amplitudes, left and right [m] (already validated by the caller).
    omegas : ndarray, shape (n,)
        road frequencies [rad/s], each > 0.
    t_end : ndarray, shape (n,)
        duration per frequency [s].
    initial : {"rest", "steady"}
        see :func:`simulate`.
    phase : float
        lag of the right road behind the left [rad] (:attr:`Road.phase`).
    window_from : float
        where the statistics window starts, as a fraction of ``t_end`` (0 or 0.5).
    contact_only : bool
        keep the tyres on the road whatever their extension (the linear model:
        used for the first lift-off from rest, :func:`halfcar.analysis.onset.rest_onset`).
    serial : bool
        run on one thread (otherwise on :func:`sweep_threads` threads; the numbers are the same).
    options : SolverOptions

    Raises
    ------
    BudgetError
        if the whole sweep would exceed ``options.max_sweep_steps``.
    """
    if initial not in ("rest", "steady"):
        raise ValueError(f"`initial` must be 'rest' or 'steady', got {initial!r}")
    omegas = np.ascontiguousarray(omegas, dtype=float)
    t_end = np.ascontiguousarray(t_end, dtype=float)
    flow, levels = sweep_flow(vehicle, y01, y02, omegas, (0.0, -phase), options)
    if window_from not in (0.0, 0.5):
        raise ValueError(f"`window_from` must be 0 or 0.5, got {window_from!r}")
    x_T = np.full(2, _NO_LIFT) if contact_only else flow.x_T
    hs = flow.steps[levels]
    total = float(np.sum(np.ceil(t_end / hs)))
    if total > options.max_sweep_steps:
        raise BudgetError(
            f"the sweep needs about {total:.3g} steps, over the budget of {options.max_sweep_steps}; "
            "use fewer `points`, a smaller `t_min` or fewer `periods`"
        )
    n = len(omegas)
    if initial == "steady":
        w_init = np.array([linear_steady_state(flow.systems, w) for w in omegas])
    else:
        w_init = np.tile(_rest(vehicle, flow.systems), (n, 1))
    modes = np.zeros(n, np.int64) if contact_only else np.array(
        [flow.mode_of(w, om) for w, om in zip(w_init, omegas, strict=True)], np.int64)
    # One block of runs per thread, dealt round-robin by cost so that every
    # block gets an equal share.
    threads = 1 if serial else min(sweep_threads(), n)
    by_cost = np.argsort(-(t_end / hs), kind="stable").astype(np.int64)
    blocks = [np.ascontiguousarray(by_cost[b::threads]) for b in range(threads)]  # one layout: one build
    peaks = np.zeros((n, 6))
    air = np.zeros((n, 2))
    info = np.zeros((n, 3), np.int64)

    def work(order: NDArray[np.int64]) -> None:
        _kernels.sweep(omegas, order, flow.systems.A, flow.forcing, flow.systems.b_const, flow.E, flow.cE,
                       levels, hs, flow.nt, flow.apow, flow.road, x_T, w_init, modes, t_end,
                       window_from * t_end, options.max_events, peaks, air, info)

    _in_threads(work, blocks)
    if np.any(info[:, 0] == _kernels.STATUS_EVENT_BUDGET):
        bad = omegas[info[:, 0] == _kernels.STATUS_EVENT_BUDGET][0]
        raise BudgetError(f"more than {options.max_events} events at omega = {bad:g} rad/s: budget exceeded")
    return PeakResponse(omega=omegas, t_end=t_end, peaks=peaks[:, :4].copy(), extension=peaks[:, 4:].copy(),
                        airborne=air / ((1.0 - window_from) * t_end)[:, None],
                        n_events=info[:, 2].copy(), n_steps=info[:, 1].copy())
