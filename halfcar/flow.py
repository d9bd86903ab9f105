"""The exact flow of the half-car, prepared for the compiled kernel.

Everything that does not depend on the road frequency is computed here once
per vehicle and road amplitude: the four contact modes' systems, the exact
step exponentials ``E(h)``, ``cE(h)`` for a few step sizes, and the Taylor
tables of partial steps.  :meth:`ExactFlow.run` then integrates one road
frequency from any state, exactly, with lift-off and touch-down located (see
:mod:`halfcar._kernels` for the method), optionally carrying the tangent
dynamics.  The time-response, sweep, orbit and bifurcation code all run
through it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from numpy.typing import NDArray
from threadpoolctl import ThreadpoolController

from . import _kernels
from .model import ModeSystems, fastest_rate, mode_systems
from .params import VehicleParams

__all__ = [
    "STATE_NAMES",
    "ExactFlow",
    "RunResult",
    "build_flow",
    "check_kinematic",
    "check_state",
    "contact_mode",
    "dyadic_levels",
    "single_threaded_blas",
]

#: Names of the 8 state components, in order.
STATE_NAMES = ("x", "phi", "x1", "x2", "x_dot", "phi_dot", "x1_dot", "x2_dot")
#: Largest accepted |state| component: positions [m, rad], rates [m/s, rad/s].
STATE_LIMITS = (10.0, 10.0, 10.0, 10.0, 1e3, 1e3, 1e3, 1e3)
_NO_BREAKS = np.zeros(1)
_HARMONIC_START = np.array([[0.0, 1.0]])


@functools.cache
def _blas_controller() -> ThreadpoolController:
    return ThreadpoolController()


def single_threaded_blas(func):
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


def check_state(value: object, name: str = "initial") -> NDArray[np.float64]:
    """Validate a state ``[x, phi, x1, x2, x_dot, phi_dot, x1_dot, x2_dot]`` (SI).

    Raises
    ------
    ValueError
        naming ``name`` when the value is not 8 finite real numbers inside
        ``STATE_LIMITS``.
    """
    try:
        if np.iscomplexobj(value):  # numpy would drop the imaginary part with only a warning
            raise TypeError
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"`{name}` must be 8 real numbers {STATE_NAMES}, got {value!r}") from None
    if arr.shape != (8,):
        raise ValueError(f"`{name}` must be 8 numbers {STATE_NAMES}, got shape {arr.shape}")
    for i, (v, limit) in enumerate(zip(arr, STATE_LIMITS, strict=True)):
        if not math.isfinite(v):
            raise ValueError(f"`{name}[{i}]` ({STATE_NAMES[i]}) must be finite, got {v!r}")
        if abs(v) > limit:
            raise ValueError(f"`{name}[{i}]` ({STATE_NAMES[i]}) must be within +-{limit:g}, got {v!r}")
    return arr.copy()


def contact_mode(w: NDArray[np.float64], road: NDArray[np.float64], x_T: NDArray[np.float64],
                 omega: float) -> int:
    """The contact mode a state at t = 0 is in, from its tyre gaps.

    A gap ``x_i - x_ri - x_Ti`` above zero is a wheel in the air; a gap at
    zero within rounding is in the air if it is opening.
    """
    mode = 0
    for wheel in range(2):
        gap = w[2 + wheel] - road[wheel, 1] - x_T[wheel]
        rate = w[6 + wheel] - omega * road[wheel, 0]
        tol = 1e-13 * max(x_T[wheel], abs(road[wheel, 0]) + abs(road[wheel, 1]))
        if gap > tol or (abs(gap) <= tol and rate > 0.0):
            mode |= 1 << wheel
    return mode


def dyadic_levels(rate: float, omegas: NDArray[np.float64], steps_per_period: int
                  ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Step sizes ``h_base / 2^j`` and the level each frequency uses.

    ``h_base = 2 pi / (N rho)`` resolves the fastest mode; a road faster than
    ``rho`` halves the step until it is resolved too, so a whole sweep needs
    only a few exponentials.
    """
    h_base = 2.0 * math.pi / (steps_per_period * rate)
    ratio = np.maximum(np.asarray(omegas, dtype=float) / rate, 1e-300)
    levels = np.maximum(0, np.ceil(np.log2(ratio) - 1e-12)).astype(np.int64)
    return h_base / 2.0 ** np.arange(levels.max() + 1), levels


def _taylor_order(product: float) -> int:
    """Terms of the Taylor series of partial steps: ``(1.5 x)^n / n! < 1e-18``, x = h max(rho, omega)."""
    x = 1.5 * product
    nt, term = 1, x
    while term > 1e-18 and nt < 60:
        nt += 1
        term *= x / nt
    return max(nt, 8)


@dataclass(frozen=True)
class RunResult:
    """What one kernel run returns (arrays as the kernel filled them).

    Attributes
    ----------
    states : ndarray, shape (n_stops + 1, 8)
        the state at t = 0 and at every stop (when recorded).
    modes : ndarray of int, shape (n_stops + 1,)
        contact mode at those times.
    event_t, event_wheel, event_kind, event_states : ndarray
        the event log (time [s], wheel 0/1, +1 lift-off / -1 touch-down, state).
    tangent : ndarray, shape (8, 8)
        the carried tangent matrix (monodromy) or, in column 0, the tangent vector.
    lyapunov_sum : tuple (float, float)
        sum of log growth of the tangent vector, and the time it was summed over [s].
    peaks : ndarray, shape (4,)
        max |q_j| over the statistics window [m, rad].
    extension : ndarray, shape (2,)
        max tyre extension ``x_i - x_ri`` over the window [m] (-inf if the window is empty).
    stop_peaks : ndarray, shape (n_stops, 4) or (0, 4)
        max |q_j| over the windowed part of each interval between stops, when asked for.
    airborne : ndarray, shape (2,)
        time each wheel spent in the air in the window [s].
    status, n_steps, n_events : int
    """

    states: NDArray[np.float64]
    modes: NDArray[np.int64]
    event_t: NDArray[np.float64]
    event_wheel: NDArray[np.int64]
    event_kind: NDArray[np.int64]
    event_states: NDArray[np.float64]
    tangent: NDArray[np.float64]
    lyapunov_sum: tuple[float, float]
    peaks: NDArray[np.float64]
    extension: NDArray[np.float64]
    stop_peaks: NDArray[np.float64]
    airborne: NDArray[np.float64]
    status: int
    n_steps: int
    n_events: int

    @property
    def final(self) -> NDArray[np.float64]:
        """The state at the last stop."""
        return self.states[-1]


@dataclass(frozen=True)
class ExactFlow:
    """Frequency-independent pieces of the exact flow for one vehicle and road.

    Attributes
    ----------
    systems : ModeSystems
        the four contact modes, forcing for the road ``systems.road``.
    x_T : ndarray, shape (2,)
        static tyre compressions [m].
    rate : float
        fastest eigenvalue modulus of any mode [rad/s].
    steps : ndarray, shape (L,)
        the step sizes ``E`` and ``cE`` are for [s].
    E, cE : ndarray, shapes (4, L, 8, 8), (4, L, 8)
        exact propagators of ``w' = A w + b_const`` over each step.
    nt : int
        Taylor order of partial steps.
    apow : ndarray, shape (4, 8, 8, nt)
        ``A^n / (n + 1)!`` per mode, indexed ``[mode, row, column, n]`` (the
        kernel reads one row's coefficients of every order at once).
    forcing : ndarray, shape (4, 8, p)
        ``B``: how the road's input state ``u`` drives each mode.
    kind : int
        the road's input model: ``_kernels.KIND_HARMONIC`` (``u = [sin wt,
        cos wt]``) or ``_kernels.KIND_RAMP`` (piecewise linear, ``u = [r1, r2,
        r1', r2']`` reset at every segment start).
    C : ndarray, shape (2, p)
        the road under wheel i is ``C[i] . u`` [m].
    breaks, ub : ndarray, shapes (K,), (K, p)
        a ramp road's segment start times [s] and input state at each.
    """

    systems: ModeSystems
    x_T: NDArray[np.float64]
    rate: float
    steps: NDArray[np.float64]
    E: NDArray[np.float64]
    cE: NDArray[np.float64]
    nt: int
    apow: NDArray[np.float64]
    forcing: NDArray[np.float64]
    kind: int = _kernels.KIND_HARMONIC
    C: NDArray[np.float64] | None = None
    breaks: NDArray[np.float64] = field(default_factory=lambda: _NO_BREAKS)
    ub: NDArray[np.float64] = field(default_factory=lambda: _HARMONIC_START)

    @property
    def road(self) -> NDArray[np.float64]:
        """How the road reads off the input state, ``C`` (2, p) [m]; for a harmonic road ``(s_i, c_i)``."""
        return self.systems.road if self.C is None else self.C

    def start_input(self, omega: float) -> NDArray[np.float64]:
        """The road's input state at t = 0."""
        if self.kind == _kernels.KIND_HARMONIC:
            return np.array([0.0, 1.0])
        return self.ub[0].copy()

    def mode_of(self, w: NDArray[np.float64], omega: float) -> int:
        """The contact mode of state ``w`` at t = 0 (see :func:`contact_mode`)."""
        if self.kind == _kernels.KIND_HARMONIC:
            return contact_mode(w, self.systems.road, self.x_T, omega)
        u0 = self.ub[0]
        C = self.road
        return contact_mode(w, np.column_stack([C[:, 2:] @ u0[2:], C[:, :2] @ u0[:2]]), self.x_T, 1.0)

    def level_for(self, omega: float) -> int:
        """Index of the largest step that resolves ``omega`` (for dyadic steps)."""
        for level, h in enumerate(self.steps):
            if h * max(self.rate, omega) <= self.steps[0] * self.rate * (1.0 + 1e-12):
                return level
        raise ValueError(f"`omega` = {omega:g} rad/s is faster than the steps this flow was built for")

    def run(
        self,
        omega: float,
        level: int,
        w_init: NDArray[np.float64],
        stops: NDArray[np.float64],
        *,
        mode: int | None = None,
        t_window: float = math.inf,
        record: bool = True,
        events: int = 0,
        max_events: int = 1_000_000,
        tangent: int = _kernels.TANGENT_NONE,
        tangent_init: NDArray[np.float64] | None = None,
        lyapunov_from: int = 0,
        stop_peaks: bool = False,
    ) -> RunResult:
        """Integrate from ``w_init`` at t = 0 through every time in ``stops``.

        Parameters
        ----------
        omega : float
            road frequency [rad/s].
        level : int
            which of ``steps`` to use.
        w_init : ndarray, shape (8,)
            state at t = 0.
        stops : ndarray
            increasing output times [s]; the run ends at the last.
        mode : int, optional
            contact mode of ``w_init``; default from its gaps.
        t_window : float
            peaks and airborne times are collected from this time on [s].
        record : bool
            record the state at every stop.
        events : int
            capacity of the event log (0: count events only).
        tangent : int
            ``_kernels.TANGENT_*``: carry a tangent matrix or vector.
        tangent_init : ndarray, shape (8, 8), optional
            initial tangent (identity for the matrix, ``e_0`` for the vector by default).
        lyapunov_from : int
            first stop whose growth counts towards ``lyapunov_sum``.
        stop_peaks : bool
            also log the peak |q_j| of every interval between stops.
        """
        stops = np.ascontiguousarray(stops, dtype=float)
        w0 = np.ascontiguousarray(w_init, dtype=float)
        mode0 = self.mode_of(w0, omega) if mode is None else int(mode)
        n = stops.shape[0]
        rec_w = np.empty((n + 1 if record else 0, 8))
        rec_mode = np.empty(n + 1 if record else 0, np.int64)
        ev_t = np.empty(events)
        ev_wheel = np.empty(events, np.int64)
        ev_kind = np.empty(events, np.int64)
        ev_w = np.empty((events, 8))
        if tangent_init is not None:
            tan = np.array(tangent_init, dtype=float, order="C")
        else:
            tan = np.eye(8)
        lyap = np.zeros(2)
        peaks = np.zeros(6)
        per_stop = np.zeros((n if stop_peaks else 0, 4))
        air = np.zeros(2)
        info = np.zeros(3, np.int64)
        h = float(self.steps[level])
        # Plain float / int / bool scalars: numba compiles the kernel once per argument type.
        _kernels.run(self.kind, float(omega), self.systems.A, self.forcing, self.systems.b_const, self.E,
                     self.cE, int(level), h, self.nt, self.apow, self.road, self.breaks, self.ub, self.x_T,
                     w0, mode0, float(t_window), stops, bool(record), rec_w, rec_mode, ev_t, ev_wheel,
                     ev_kind, ev_w, int(max_events), int(tangent), tan, int(lyapunov_from), lyap, peaks,
                     per_stop, air, info)
        n_events = int(info[2])
        kept = min(n_events, events)
        return RunResult(
            states=rec_w, modes=rec_mode, event_t=ev_t[:kept], event_wheel=ev_wheel[:kept],
            event_kind=ev_kind[:kept], event_states=ev_w[:kept], tangent=tan,
            lyapunov_sum=(float(lyap[0]), float(lyap[1])), peaks=peaks[:4].copy(),
            extension=peaks[4:].copy(), stop_peaks=per_stop, airborne=air,
            status=int(info[0]), n_steps=int(info[1]), n_events=n_events,
        )


def _propagators(systems: ModeSystems, steps: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """``E(h), cE(h)`` of ``e' = A e + b_const`` for every mode and step, shapes (4, L, 8, 8), (4, L, 8)."""
    aug = np.zeros((4, len(steps), 9, 9))
    aug[:, :, :8, :8] = systems.A[:, None] * steps[None, :, None, None]
    aug[:, :, :8, 8] = systems.b_const[:, None] * steps[None, :, None]
    expo = scipy.linalg.expm(aug)
    return np.ascontiguousarray(expo[:, :, :8, :8]), np.ascontiguousarray(expo[:, :, :8, 8])


def check_kinematic(A: NDArray[np.float64], B: NDArray[np.float64], b_const: NDArray[np.float64]) -> None:
    """Raise unless every mode's position rows are ``q' = q'`` exactly (the kernel relies on it).

    The kernel does not multiply out those rows of ``A`` (``[0 I]``), ``B``
    and ``b_const`` (zero): see :mod:`halfcar._kernels.series`.
    """
    if (np.any(A[:, :4, :4] != 0.0) or np.any(A[:, :4, 4:] != np.eye(4)) or np.any(B[:, :4] != 0.0)
            or np.any(b_const[:, :4] != 0.0)):
        raise ValueError("the mode systems must have the kinematic rows q' = q' exactly")


def build_flow(
    vehicle: VehicleParams,
    y01: float,
    y02: float,
    steps: NDArray[np.float64] | None = None,
    *,
    phases: tuple[float, float] = (0.0, 0.0),
    omega_max: float = 0.0,
    steps_per_period: int = 8,
    systems: ModeSystems | None = None,
) -> ExactFlow:
    """The exact flow for ``vehicle`` on the road ``x_ri = y0i sin(omega t + phase_i)``.

    Parameters
    ----------
    vehicle : VehicleParams
    y01, y02 : float
        road amplitudes [m].
    steps : ndarray, optional
        step sizes to prepare [s]; default the dyadic levels that resolve
        every frequency up to ``omega_max`` with ``steps_per_period`` steps.
    phases : (float, float)
        road phases at t = 0 [rad].
    omega_max : float
        fastest road frequency the flow will be run at [rad/s].
    steps_per_period : int
        steps per shortest period (detection resolution, not accuracy).
    systems : ModeSystems, optional
        the mode systems, when the caller has them already (same road).
    """
    systems = mode_systems(vehicle, y01, y02, *phases) if systems is None else systems
    rate = fastest_rate(systems)
    if steps is None:
        steps, _ = dyadic_levels(rate, np.array([max(omega_max, 1e-300)]), steps_per_period)
    steps = np.ascontiguousarray(steps, dtype=float)
    # Every run uses a step that resolves both the fastest mode and its road
    # frequency (see `level_for`); the worst product sets the Taylor order.
    nt = _taylor_order(max(float(np.max(steps)) * rate, float(np.min(steps)) * omega_max))
    check_kinematic(systems.A, systems.forcing, systems.b_const)
    apow = np.empty((4, 8, 8, nt))
    power = np.broadcast_to(np.eye(8), (4, 8, 8))
    for n in range(nt):
        apow[:, :, :, n] = power / math.factorial(n + 1)
        power = power @ systems.A
    E, cE = _propagators(systems, steps)
    return ExactFlow(systems=systems, x_T=np.array(vehicle.static_compressions), rate=rate, steps=steps,
                     E=E, cE=cE, nt=nt, apow=apow, forcing=systems.forcing)
