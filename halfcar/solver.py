"""Exact piecewise-linear time integration with event-located lift-off.

Inside each contact mode the motion is linear, so it is propagated exactly
(matrix exponentials, see :mod:`halfcar._kernels`); a wheel leaves or
regains the road exactly where its tyre gap ``g_i = x_i - x_ri - x_Ti``
crosses zero, located to ``1e-12`` s.  The solver never integrates across a
switch, so no step-size control or tolerance is involved.

Public entry points: :func:`simulate` (one road, one time response) and
:func:`steady_peaks` (many frequencies in one compiled, parallel call).
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass

import numba
import numpy as np
import scipy.linalg
from numpy.typing import NDArray
from threadpoolctl import ThreadpoolController

from . import _kernels
from .model import ModeSystems, fastest_rate, mode_systems
from .params import Road, VehicleParams, check_int, check_real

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
    "simulate",
    "steady_peaks",
]

#: Indicator values of eqs. 11-12 while a wheel is in the air.
INDICATOR_LEFT = 0.05
INDICATOR_RIGHT = -0.05
#: Longest simulated duration accepted [s].
MAX_T_END = 10_000.0
#: Most output samples of one time response.
MAX_SAMPLES = 2_000_000


#: pid of the process in which the parallel sweep kernel started its thread pool.
_parallel_owner: int | None = None


def _sweep_kernel():
    """The parallel kernel, or the serial one in a process forked after the pool started.

    numba's OpenMP layer terminates a forked child that enters a pool
    started by its parent ("fork() called from a process already using GNU
    OpenMP"); gunicorn, Dash background jobs and Celery all fork.
    """
    global _parallel_owner
    pid = os.getpid()
    if _parallel_owner is None:
        _parallel_owner = pid
    return _kernels.sweep if _parallel_owner == pid else _kernels.sweep_serial


@functools.cache
def _blas_controller() -> ThreadpoolController:
    return ThreadpoolController()


def _single_threaded_blas(func):
    """Run ``func`` with BLAS limited to one thread.

    After a call, OpenBLAS worker threads busy-wait for more work; on a
    2-core machine they take the core that the compiled sweep runs its
    second thread on (measured: the parallel sweep ran no faster than serial,
    41 ms instead of 69 ms once limited).  Our matrices are 8 x 8: threaded
    BLAS gains nothing on them.
    """

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with _blas_controller().limit(limits=1, user_api="blas"):
            return func(*args, **kwargs)

    return wrapper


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
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"`{name}` must be a positive integer, got {value!r}")
        if self.steps_per_period < 6:
            raise ValueError(f"`steps_per_period` must be >= 6, got {self.steps_per_period!r}")


DEFAULT_OPTIONS = SolverOptions()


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
    road : Road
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
    road: Road
    initial: str = "rest"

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
        return sum(1 for ev in self.events if ev.wheel == wheel and ev.kind == "lift-off")

    def airborne_intervals(self, wheel: int) -> list[tuple[float, float]]:
        """``[(lift-off, touch-down), ...]`` of ``wheel`` (1 or 2) from the located events [s].

        An interval still open at the end closes at ``t_end``.
        """
        intervals, since = [], None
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
    airborne: NDArray[np.float64]
    n_events: NDArray[np.int64]
    n_steps: NDArray[np.int64]


@dataclass(frozen=True)
class _Flow:
    """Frequency-independent pieces of the exact flow for one vehicle and road amplitude."""

    systems: ModeSystems
    y0: NDArray[np.float64]
    x_T: NDArray[np.float64]
    nt: int  # Taylor order of partial steps
    apow: NDArray[np.float64]  # (4, nt, 8, 8): A^n / (n + 1)!


def _flow(vehicle: VehicleParams, systems: ModeSystems, rate: float, y01: float, y02: float,
          longest_step: float) -> _Flow:
    # Taylor order for partial steps: (r h)^n / n! below 1e-18 with margin r = 1.5 rho.
    x = 1.5 * rate * longest_step
    nt, term = 1, x
    while term > 1e-18 and nt < 60:
        nt += 1
        term *= x / nt
    nt = max(nt, 8)
    apow = np.empty((4, nt, 8, 8))
    for mode in range(4):
        power = np.eye(8)
        for n in range(nt):
            apow[mode, n] = power / math.factorial(n + 1)
            power = power @ systems.A[mode]
    return _Flow(systems=systems, y0=np.array([y01, y02]),
                 x_T=np.array(vehicle.static_compressions), nt=nt, apow=apow)


def _propagators(systems: ModeSystems, steps: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """``E(h), cE(h)`` of ``e' = A e + b_const`` for every mode and step, shapes (4, L, 8, 8), (4, L, 8)."""
    aug = np.zeros((4, len(steps), 9, 9))
    aug[:, :, :8, :8] = systems.A[:, None] * steps[None, :, None, None]
    aug[:, :, :8, 8] = systems.b_const[:, None] * steps[None, :, None]
    expo = scipy.linalg.expm(aug)
    return np.ascontiguousarray(expo[:, :, :8, :8]), np.ascontiguousarray(expo[:, :, :8, 8])


def _harmonic(systems: ModeSystems, omegas: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """Particular solution ``XR + i XI = (i w I - A)^-1 b_sin`` per frequency and mode, (n, 4, 8) each."""
    lhs = 1j * omegas[:, None, None, None] * np.eye(8) - systems.A[None]
    rhs = np.broadcast_to(systems.b_sin[None, :, :, None], (len(omegas), 4, 8, 1))
    with np.errstate(all="ignore"):
        x = np.linalg.solve(lhs, rhs.astype(complex))[..., 0]
    # With c > 0 the amplification stays far below this; only an undamped
    # resonance (c = 0, omega on a natural frequency) gets near it.
    bound = 1e6 * max(float(np.abs(systems.b_sin).max()), 1e-300)
    if not np.all(np.isfinite(x)) or np.abs(x[..., 4:]).max() > bound:
        raise ValueError(
            "`omega` is on an undamped natural frequency (`c` = 0): "
            "the response has no bounded harmonic part"
        )
    return np.ascontiguousarray(x.real), np.ascontiguousarray(x.imag)


def _check_initial(initial: str) -> str:
    if initial not in ("rest", "steady"):
        raise ValueError(f"`initial` must be 'rest' or 'steady', got {initial!r}")
    return initial


@_single_threaded_blas
def simulate(
    vehicle: VehicleParams,
    road: Road,
    t_end: float = 5.0,
    samples: int = 2001,
    *,
    initial: str = "rest",
    options: SolverOptions = DEFAULT_OPTIONS,
) -> TimeResponse:
    """Time response on the road ``x_ri = y0i sin(omega t)`` over [0, t_end].

    Parameters
    ----------
    vehicle : VehicleParams
    road : Road
    t_end : float
        simulated duration [s], in (0, 10000].
    samples : int
        number of output samples, equally spaced on [0, t_end], 2 or more.
    initial : {"rest", "steady"}
        start from static equilibrium at rest (the paper), or on the linear
        steady-state orbit (all wheels down), which removes the transient.
    options : SolverOptions
        step and event budgets.

    Returns
    -------
    TimeResponse

    Raises
    ------
    ValueError
        bad ``t_end`` or ``samples``.
    BudgetError
        the run would exceed ``options.max_steps`` or ``options.max_events``.
    """
    t_end = check_real("t_end", t_end, (0.0, False, MAX_T_END, True, "s"))
    samples = check_int("samples", samples, 2, MAX_SAMPLES)
    _check_initial(initial)

    omega = road.omega
    spacing = t_end / (samples - 1)
    systems = mode_systems(vehicle, road.y01, road.y02)
    rate = fastest_rate(systems)
    h_max = 2.0 * math.pi / (options.steps_per_period * max(rate, omega))
    substeps = max(1, math.ceil(spacing / h_max * (1.0 - 1e-12)))
    h = spacing / substeps
    n_steps = (samples - 1) * substeps
    if n_steps > options.max_steps:
        raise BudgetError(
            f"`t_end` = {t_end:g} s needs {n_steps} steps at omega = {omega:g} rad/s, "
            f"over the budget of {options.max_steps}"
        )
    flow = _flow(vehicle, systems, rate, road.y01, road.y02, h)
    E, cE = _propagators(flow.systems, np.array([h]))
    XR, XI = _harmonic(flow.systems, np.array([omega]))
    w_init = XI[0, 0].copy() if initial == "steady" else np.zeros(8)
    stops = spacing * np.arange(1, samples)
    stops[-1] = t_end
    rec_w = np.empty((samples, 8))
    rec_mode = np.empty(samples, np.int64)
    cap = min(options.max_events, 10 * n_steps + 16)
    ev_t = np.empty(cap)
    ev_wheel = np.empty(cap, np.int64)
    ev_kind = np.empty(cap, np.int64)
    ev_w = np.empty((cap, 8))
    peaks = np.zeros(4)
    air = np.zeros(2)
    info = np.zeros(3, np.int64)
    _kernels.run(omega, flow.systems.A, flow.systems.b_sin, flow.systems.b_const, E, cE, 0, h,
                 flow.nt, flow.apow, XR[0], XI[0], flow.y0, flow.x_T, w_init, t_end, np.inf,
                 stops, True, rec_w, rec_mode, ev_t, ev_wheel, ev_kind, ev_w, options.max_events,
                 peaks, air, info)
    if info[0] == _kernels.STATUS_EVENT_BUDGET:
        raise BudgetError(f"more than {options.max_events} lift-off/touch-down events: budget exceeded")
    n_events = int(info[2])
    t = np.concatenate(([0.0], stops))
    events = tuple(
        Event(float(ev_t[i]), int(ev_wheel[i]) + 1, "lift-off" if ev_kind[i] > 0 else "touch-down")
        for i in range(n_events)
    )
    sin_wt = np.sin(omega * t)
    xr = np.column_stack((road.y01 * sin_wt, road.y02 * sin_wt))
    airborne = np.column_stack(((rec_mode & 1) != 0, (rec_mode & 2) != 0))
    return TimeResponse(t=t, q=rec_w[:, :4].copy(), q_dot=rec_w[:, 4:].copy(), xr=xr,
                        airborne=airborne, events=events, event_states=ev_w[:n_events].copy(),
                        n_steps=int(info[1]),
                        vehicle=vehicle, road=road, initial=initial)


@_single_threaded_blas
def steady_peaks(
    vehicle: VehicleParams,
    y01: float,
    y02: float,
    omegas: NDArray[np.float64],
    t_end: NDArray[np.float64],
    *,
    initial: str = "rest",
    options: SolverOptions = DEFAULT_OPTIONS,
) -> PeakResponse:
    """Peak |q| and airborne fractions over [t_end/2, t_end] for many road frequencies.

    One compiled call runs every frequency, in parallel; per frequency the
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
    options : SolverOptions

    Raises
    ------
    BudgetError
        if the whole sweep would exceed ``options.max_sweep_steps``.
    """
    _check_initial(initial)
    omegas = np.ascontiguousarray(omegas, dtype=float)
    t_end = np.ascontiguousarray(t_end, dtype=float)
    systems = mode_systems(vehicle, y01, y02)
    rate = fastest_rate(systems)
    h_base = 2.0 * math.pi / (options.steps_per_period * rate)
    # Steps are h_base / 2^level, so a sweep needs only a few exponentials.
    levels = np.maximum(0, np.ceil(np.log2(np.maximum(omegas / rate, 1e-300)) - 1e-12)).astype(np.int64)
    steps = h_base / 2.0 ** np.arange(levels.max() + 1)
    hs = steps[levels]
    total = float(np.sum(np.ceil(t_end / hs)))
    if total > options.max_sweep_steps:
        raise BudgetError(
            f"the sweep needs about {total:.3g} steps, over the budget of {options.max_sweep_steps}; "
            "use fewer `points`, a smaller `t_min` or fewer `periods`"
        )
    flow = _flow(vehicle, systems, rate, y01, y02, h_base)
    E, cE = _propagators(flow.systems, steps)
    XR, XI = _harmonic(flow.systems, omegas)
    n = len(omegas)
    w_init = XI[:, 0].copy() if initial == "steady" else np.zeros((n, 8))
    # numba splits the prange into one contiguous block per thread: deal the
    # runs out round-robin by cost so that every block gets an equal share.
    kernel = _sweep_kernel()
    by_cost = np.argsort(-(t_end / hs), kind="stable")
    threads = numba.get_num_threads() if kernel is _kernels.sweep else 1
    order = np.concatenate([by_cost[b::threads] for b in range(threads)]).astype(np.int64)
    peaks = np.zeros((n, 4))
    air = np.zeros((n, 2))
    info = np.zeros((n, 3), np.int64)
    kernel(omegas, order, flow.systems.A, flow.systems.b_sin, flow.systems.b_const, E, cE,
                   levels, hs, flow.nt, flow.apow, XR, XI, flow.y0, flow.x_T, w_init, t_end,
                   options.max_events, peaks, air, info)
    if np.any(info[:, 0] == _kernels.STATUS_EVENT_BUDGET):
        bad = omegas[info[:, 0] == _kernels.STATUS_EVENT_BUDGET][0]
        raise BudgetError(f"more than {options.max_events} events at omega = {bad:g} rad/s: budget exceeded")
    return PeakResponse(omega=omegas, t_end=t_end, peaks=peaks, airborne=air / (0.5 * t_end)[:, None],
                        n_events=info[:, 2].copy(), n_steps=info[:, 1].copy())


def warm_up() -> None:
    """Compile the kernels, or load them from numba's on-disk cache, with two tiny runs.

    Run at image build time (``python -m halfcar warmup``) so that the cache
    is filled, and in every server worker before its first request.
    """
    road = Road.equal(0.1, 20.0)
    vehicle = VehicleParams()
    simulate(vehicle, road, 0.5, 3)
    steady_peaks(vehicle, 0.1, 0.1, np.array([20.0, 70.0]), np.array([0.5, 0.5]))
