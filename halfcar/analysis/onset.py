"""Where the wheels start to leave the road: two boundaries in the (omega, y0) plane.

* **steady-state (grazing) onset** ``y0*(omega) = min_i x_Ti / |H_i(omega) - 1|``:
  the smallest equal road amplitude at which a tyre deflection of the linear
  steady state reaches its static compression (:func:`liftoff_onset`);
* **first lift-off from rest** ``y0_rest(omega)``: the smallest amplitude at
  which a run from rest (the paper's experiment, over the paper's window
  ``t_end = max(t_min, periods 2 pi / omega)``) lifts a wheel at all
  (:func:`rest_onset`).  Until the first lift-off the motion is linear in
  ``y0``, so ``y0_rest = min_i x_Ti / max_t d_i(t)`` with ``d_i`` the tyre
  extension per metre of road -- exact, from one run per frequency.
* **the separation point S** of the window sweep for one road
  (:func:`separation_point`): the first grid frequency at which a run from
  rest lifts a wheel, from the closed-form contact motion (modes of the
  linear system plus its steady state), without running the sweep.

The transient from rest overshoots the steady state, so ``y0_rest <= y0*``
wherever the run is long enough to reach the steady state: a wheel leaves
the road from rest at a smaller amplitude -- and, for a fixed amplitude, at a
lower frequency (the paper's separation point S) -- than once the motion has
settled (the steady onset).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..model import mode_systems
from ..params import VehicleParams, check_int, check_real
from ..solver import DEFAULT_OPTIONS, MAX_T_END, SolverOptions, steady_peaks
from .linear import as_omegas, frequency_grid, linear_response

__all__ = ["OnsetResult", "RestOnset", "liftoff_onset", "rest_onset", "separation_point"]


@dataclass(frozen=True)
class OnsetResult:
    """Lift-off onset amplitude from the linear steady state.

    Attributes
    ----------
    omega : ndarray, shape (n,)
        road frequencies [rad/s].
    per_wheel : ndarray, shape (n, 2)
        equal road amplitude at which the left / right tyre deflection
        amplitude of the *linear* steady state reaches its static
        compression ``x_Ti`` [m].  Only the smaller of the two is where an
        orbit grazes: above it one wheel is in the air and the orbit is no
        longer the linear one (see :meth:`boundary`).
    y0_onset : ndarray, shape (n,)
        the smaller of the two: below it no wheel leaves the road [m].
    first_wheel : ndarray of int, shape (n,)
        which wheel leaves first, 1 (left) or 2 (right).
    """

    omega: NDArray[np.float64]
    per_wheel: NDArray[np.float64]
    y0_onset: NDArray[np.float64]
    first_wheel: NDArray[np.int64]

    def boundary(self, wheel: int) -> NDArray[np.float64]:
        """``y0_onset`` where ``wheel`` (1 or 2) is the one that lifts first, NaN elsewhere [m].

        The onset boundary split by the wheel that leaves the road; each part
        also keeps its neighbouring grid points, so that drawn the two parts
        meet.
        """
        wheel = check_int("wheel", wheel, 1, 2)
        own = self.first_wheel == wheel
        near = own | np.r_[own[1:], False] | np.r_[False, own[:-1]]
        return np.where(near, self.per_wheel[:, wheel - 1], np.nan)

    def columns(self) -> dict[str, NDArray]:
        """CLI/CSV columns: omega, y0_onset, first_wheel."""
        return {"omega": self.omega, "y0_onset": self.y0_onset, "first_wheel": self.first_wheel}


def liftoff_onset(vehicle: VehicleParams, omega: ArrayLike, phase: float = 0.0) -> OnsetResult:
    """Smallest equal road amplitude at which a wheel leaves the road (linear steady state).

    In contact the tyre deflection is ``y0 |H_i(omega) - 1|`` in amplitude,
    with ``H_i`` the wheel's transfer function per metre of (equal) road; the
    wheel lifts when it reaches the static compression ``x_Ti``.  Exact for
    the steady state; a transient from rest can lift a wheel slightly earlier.
    ``phase``: lag of the right road behind the left [rad].
    """
    lin = linear_response(vehicle, omega, 1.0, 1.0, phase)
    x_T = np.array(vehicle.static_compressions)
    with np.errstate(divide="ignore"):
        per_wheel = x_T / np.abs(lin.tyre)
    first = np.argmin(per_wheel, axis=1)
    return OnsetResult(
        omega=lin.omega, per_wheel=per_wheel, y0_onset=per_wheel[np.arange(len(first)), first],
        first_wheel=(first + 1).astype(np.int64),
    )


@dataclass(frozen=True)
class RestOnset:
    """First lift-off from rest: the smallest equal road amplitude that lifts a wheel within the run.

    Attributes
    ----------
    omega : ndarray, shape (n,)
        road frequencies [rad/s].
    t_end : ndarray, shape (n,)
        the run's duration, ``max(t_min, periods 2 pi / omega)`` [s].
    per_wheel : ndarray, shape (n, 2)
        the amplitude at which the left / right wheel would first lift on the
        tyres-down motion from rest [m].  Only the smaller of the two is a
        lift-off of the real motion: above it one wheel is in the air and the
        other's motion is no longer the linear one (the audit found the other
        entry 0.06 % off a bisection with :func:`halfcar.simulate`).
    y0_rest : ndarray, shape (n,)
        the smaller of the two [m].
    first_wheel : ndarray of int, shape (n,)
        which wheel lifts first, 1 (left) or 2 (right).
    """

    omega: NDArray[np.float64]
    t_end: NDArray[np.float64]
    per_wheel: NDArray[np.float64]
    y0_rest: NDArray[np.float64]
    first_wheel: NDArray[np.int64]

    def columns(self) -> dict[str, NDArray]:
        """CLI/CSV columns: omega, y0_rest, first_wheel_rest."""
        return {"omega": self.omega, "y0_rest": self.y0_rest, "first_wheel_rest": self.first_wheel}


def rest_onset(vehicle: VehicleParams, omega: ArrayLike, *, t_min: float = 6.0, periods: float = 20.0,
               options: SolverOptions = DEFAULT_OPTIONS) -> RestOnset:
    """Smallest equal road amplitude at which a run from rest lifts a wheel within the paper's window.

    Until the first lift-off the motion is linear in ``y0``: one exact run
    per frequency with the tyres held on the road and 1 m of road gives the
    largest tyre extension per metre ``max_t d_i`` (located exactly between
    steps), and ``y0_rest = min_i x_Ti / max_t d_i``.

    Parameters
    ----------
    vehicle : VehicleParams
    omega : array_like
        road frequencies [rad/s].
    t_min, periods : float
        the run's duration rule ``t_end = max(t_min, periods 2 pi / omega)`` [s, -],
        as in :func:`halfcar.analysis.sweep.sweep`.
    options : SolverOptions
    """
    omegas = as_omegas(omega)
    t_min = check_real("t_min", t_min, (0.0, False, 1e4, True, "s"))
    periods = check_real("periods", periods, (0.0, False, 1e6, True, "-"))
    t_end = np.maximum(t_min, periods * 2 * np.pi / omegas)
    runs = steady_peaks(vehicle, 1.0, 1.0, omegas, t_end, window_from=0.0, contact_only=True, options=options)
    x_T = np.array(vehicle.static_compressions)
    with np.errstate(divide="ignore"):
        per_wheel = np.where(runs.extension > 0, x_T / runs.extension, np.inf)
    first = np.argmin(per_wheel, axis=1)
    return RestOnset(omega=omegas, t_end=t_end, per_wheel=per_wheel,
                     y0_rest=per_wheel[np.arange(omegas.size), first],
                     first_wheel=(first + 1).astype(np.int64))


#: Samples per period of the fastest oscillation when the closed-form motion is scanned for its maximum.
_SCAN_PER_PERIOD = 16
#: Sub-samples of a scan interval whose bound comes within reach of the static compression.
_REFINE = 32
#: Frequencies decided together (in grid order: the first that lifts ends the search).
_BATCH = 48
#: Eigenvector condition number above which the modal form is not trusted (the runs decide).
_MAX_COND = 1e8
#: Relative margin within which the closed form does not decide (the exact run does).
_TOL = 1e-11


class _ContactMotion:
    """The tyre extensions of a run from rest with both wheels held on the road, in closed form.

    With the wheels on the road the half-car is the linear system ``w' = A w +
    Re(f e^{i omega t})`` (contact mode 0 of :func:`halfcar.model.mode_systems`);
    from rest (``w(0) = 0``) ``w(t) = Re(W e^{i omega t}) - e^{A t} Re W`` with
    the steady state ``W = (i omega - A)^{-1} f``.  In the modes ``A = V diag(lam) V^-1``
    the extension ``x_i - x_ri`` of tyre ``i`` at frequency ``omega_j`` is

        ``d_ji(t) = Re(G_ji e^{i omega_j t}) + Re(sum_k alpha_jik e^{lam_k t})``

    (``G``: the steady extension amplitude, ``alpha``: the transient's modal
    amounts).  :meth:`lifts` decides for many frequencies at once whether
    ``max_{[0, t_end]} d_ji > x_Ti`` for a tyre.
    """

    def __init__(self, vehicle: VehicleParams, y01: float, y02: float, omegas: NDArray[np.float64]):
        self.omegas = omegas
        systems = mode_systems(vehicle, y01, y02)  # the sweep's road: both wheels in phase at t = 0
        A = systems.A[0]
        f = systems.b_cos[0] - 1j * systems.b_sin[0]
        road = systems.road[:, 1] - 1j * systems.road[:, 0]  # x_ri = Re(road_i e^{i omega t})
        self.x_T = np.array(vehicle.static_compressions)
        self.lam, V = np.linalg.eig(A)
        self.cond = float(np.linalg.cond(V))
        # no growing mode (an undamped one, c = 0, never decays: its runs are scanned whole)
        self.trusted = (math.isfinite(self.cond) and self.cond <= _MAX_COND
                        and bool(np.all(self.lam.real <= 1e-9 * np.abs(self.lam))))
        if not self.trusted:
            return
        Vi = np.linalg.inv(V)
        g = Vi @ f
        W = (g[None, :] / (1j * omegas[:, None] - self.lam[None, :])) @ V.T  # (n, 8): the steady state
        self.G = W[:, 2:4] - road[None, :]  # (n, 2)
        beta = -(W.real @ Vi.T)  # (n, 8): the modal amounts of -Re W
        self.alpha = beta[:, None, :] * V[None, 2:4, :]  # (n, 2, 8)
        self.amp = np.abs(self.G)
        self.env0 = np.abs(self.alpha).sum(axis=2)  # the transient's bound at t = 0, (n, 2)
        self.curv = np.abs(self.alpha) * np.abs(self.lam)[None, None, :] ** 2  # (n, 2, 8)
        self.tol = _TOL * (self.amp + self.env0 + self.x_T[None, :])
        self.fastest = float(np.max(np.abs(self.lam)))

    def may_lift(self) -> NDArray[np.bool_]:
        """Per frequency: False where ``|G_i| + sum_k |alpha_ik|`` stays below ``x_Ti`` (no lift-off)."""
        return np.any(self.amp + self.env0 >= self.x_T[None, :] - self.tol, axis=1)

    def decayed(self, js: NDArray[np.intp], level: NDArray[np.float64]) -> NDArray[np.float64]:
        """Per frequency and tyre, a time from which the transient's bound
        ``sum_k |alpha_jik| e^{Re lam_k t}`` stays below ``level`` (0 where it starts below; inf for
        a level <= 0), shape (len(js), 2)."""
        mag = np.abs(self.alpha[js])  # (m, 2, 8)
        sigma = self.lam.real

        def env(t: NDArray[np.float64]) -> NDArray[np.float64]:
            # A mode that does not decay (an undamped car: Re lam = 0 to rounding, either sign) keeps
            # the bound up while the bracket doubles towards 2^64 quarter-seconds ("never"); its
            # exponential may overflow to inf on the way, which compares as "above", as it should.
            with np.errstate(over="ignore"):
                return np.einsum("mik,mik->mi", mag, np.exp(t[..., None] * sigma))

        ok = (level > 0) & (env(np.zeros(level.shape)) > level)
        lo = np.zeros(level.shape)
        hi = np.where(ok, 0.25, 0.0)
        for _ in range(64):  # double until below: the bound decays at the slowest mode's rate at least
            grow = ok & (env(hi) > level)
            if not grow.any():
                break
            lo = np.where(grow, hi, lo)
            hi = np.where(grow, 2.0 * hi, hi)
        for _ in range(12):  # bisect to 1/4096 of the bracket, keeping env(hi) <= level
            mid = 0.5 * (lo + hi)
            below = env(mid) <= level
            hi = np.where(ok & below, mid, hi)
            lo = np.where(ok & ~below, mid, lo)
        return np.where(level <= 0, np.inf, hi)

    def at(self, j: NDArray[np.intp], t: NDArray[np.float64], order: int = 0) -> NDArray[np.float64]:
        """``d_ji(t)`` (``order`` 1, 2: its time derivatives) at pairs ``(j, t)``, shape (len(t), 2)."""
        iom = 1j * self.omegas[j]
        steady = (iom**order * np.exp(iom * t))[:, None] * self.G[j]
        modes = np.exp(np.outer(t, self.lam)) * self.lam[None, :] ** order  # (m, 8)
        return steady.real + np.einsum("mik,mk->mi", self.alpha[j], modes).real

    def _bound(self, j, t, d, step):
        """Upper bounds of ``d`` on ``[t, t + step]`` from the end samples: ``+ max|d''| step^2 / 8``."""
        decay = np.exp(np.outer(t, self.lam.real))  # (m, 8): |e^{lam t}|, decreasing
        curv = self.amp[j] * self.omegas[j][:, None] ** 2 + np.einsum("mik,mk->mi", self.curv[j], decay)
        return d + curv * (step**2 / 8.0)[:, None]

    def plan(self, js: NDArray[np.intp], t_end: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Per frequency index in ``js``: whether a tyre surely lifts within ``[0, t_end]`` from its steady
        amplitude alone, and else the horizon past which none can (the scan of :meth:`lifts` stops there).

        A steady amplitude ``|G_i|`` over ``x_Ti`` lifts the tyre within a road
        period once the transient's bound has decayed below the excess; a tyre
        whose steady amplitude stays below ``x_Ti`` cannot lift once the bound is
        below ``x_Ti - |G_i|``.
        """
        x_T = self.x_T[None, :]
        amp, tol = self.amp[js], self.tol[js]
        over = amp > x_T + tol
        below = amp < x_T - tol
        level = np.where(over, amp - x_T - tol, np.where(below, x_T - amp - tol, 0.0))
        t_d = self.decayed(js, level)
        period = 2.0 * math.pi / self.omegas[js][:, None]
        sure = np.any(over & (t_d + period <= t_end[:, None]), axis=1)
        latest = np.max(np.where(below, t_d, 0.0), axis=1)
        horizon = np.where(np.all(below, axis=1), np.minimum(t_end, latest), t_end)
        return sure, horizon

    def lifts(self, js: NDArray[np.intp], horizon: NDArray[np.float64]) -> NDArray:
        """Per frequency index in ``js``: 1 a tyre's extension exceeds ``x_Ti`` within ``[0, horizon]``,
        0 it does not, -1 too close to tell (within the tolerance :data:`_TOL`).

        Each motion is sampled at :data:`_SCAN_PER_PERIOD` points per period of
        its fastest oscillation, each interval bounded by its samples plus
        ``max|d''| dt^2 / 8``.  Intervals whose bound reaches ``x_Ti`` are
        sampled :data:`_REFINE` times finer, and the largest sample of those
        still in reach is polished to the local maximum by Newton on ``d'`` (a
        value reached: a lower bound).
        """
        x_T = self.x_T[None, :]
        tol = self.tol[js]
        verdict = np.zeros(js.size, np.int64)
        fastest = np.maximum(self.omegas[js], self.fastest)
        per_second = _SCAN_PER_PERIOD * fastest / (2.0 * math.pi)
        n = np.maximum(2, np.ceil(horizon * per_second).astype(np.int64) + 1)
        step = horizon / (n - 1)
        owner = np.repeat(np.arange(js.size), n)
        first = np.concatenate(([0], np.cumsum(n)[:-1]))
        k = np.arange(owner.size) - first[owner]
        t = k * step[owner]
        j = js[owner]
        d = self.at(j, t)
        over = np.any(d > x_T + tol[owner], axis=1)
        verdict[np.unique(owner[over])] = 1
        # the intervals between consecutive samples of one motion whose bound comes within reach
        inner = np.flatnonzero(k[1:] > 0)  # interval (i, i + 1) with both samples of the same motion
        top = np.maximum(d[inner], d[inner + 1])
        bound = self._bound(j[inner], t[inner], top, step[owner[inner]])
        close = inner[np.any(bound >= x_T - tol[owner[inner]], axis=1) & (verdict[owner[inner]] == 0)]
        if close.size:
            sub = np.linspace(0.0, 1.0, _REFINE + 1)
            o = np.repeat(owner[close], _REFINE + 1)
            ts = (t[close][:, None] + step[owner[close]][:, None] * sub[None, :]).ravel()
            ds = self.at(js[o], ts)
            hit = np.any(ds > x_T + tol[o], axis=1)
            verdict[np.unique(o[hit])] = 1
            ds3 = ds.reshape(close.size, _REFINE + 1, 2)
            top = np.maximum(ds3[:, :-1], ds3[:, 1:]).reshape(-1, 2)
            o_iv = np.repeat(owner[close], _REFINE)
            t_iv = ts.reshape(close.size, _REFINE + 1)[:, :-1].ravel()
            bound = self._bound(js[o_iv], t_iv, top, step[o_iv] / _REFINE)
            still = np.any(bound >= x_T - tol[o_iv], axis=1) & (verdict[o_iv] == 0)
            if np.any(still):
                # polish every sub-interval still in reach from its larger end, per tyre
                iv = np.flatnonzero(still)
                oj, lo = o_iv[iv], t_iv[iv]
                hi = lo + step[oj] / _REFINE
                for wheel in range(2):
                    s = 0.5 * (lo + hi)
                    for _ in range(10):
                        rate = self.at(js[oj], s, 1)[:, wheel]
                        curv = self.at(js[oj], s, 2)[:, wheel]
                        s = np.where(curv < 0, np.clip(s - rate / np.where(curv < 0, curv, -1.0), lo, hi), s)
                    value = self.at(js[oj], s)[:, wheel]
                    hit = value > x_T[0, wheel] + tol[oj, wheel]
                    verdict[np.unique(oj[hit])] = 1
                undecided = np.unique(oj)
                verdict[undecided[verdict[undecided] == 0]] = -1
        return verdict


def separation_point(
    vehicle: VehicleParams,
    y01: float,
    y02: float | None = None,
    omega: ArrayLike | None = None,
    *,
    t_min: float = 6.0,
    periods: float = 20.0,
    options: SolverOptions = DEFAULT_OPTIONS,
) -> float | None:
    """The separation point S of :func:`halfcar.sweep` (``separation_omega``) without running the sweep.

    S is the first frequency of ``omega`` at which a run from rest over the
    sweep's duration ``t_end = max(t_min, periods 2 pi / omega)`` lifts a
    wheel.  Until its first lift-off the half-car moves with both wheels on
    the road, a linear system whose motion from rest is known in closed form
    (:class:`_ContactMotion`): a wheel lifts within the run exactly when a
    tyre's extension ``x_i - x_ri`` exceeds its static compression ``x_Ti``
    somewhere in ``[0, t_end]``.  The frequencies are decided in order until
    the first that lifts; where the closed form cannot tell (the maximum
    within 1e-11 of ``x_Ti``, or ill-conditioned modes) the exact run of
    :func:`halfcar.solver.steady_peaks` decides, as in the sweep.

    Parameters
    ----------
    vehicle : VehicleParams
    y01 : float
        left road amplitude [m].
    y02 : float, optional
        right road amplitude [m]; default ``y01``.
    omega : array_like, optional
        road frequencies [rad/s], taken in increasing order; default :func:`frequency_grid`.
    t_min, periods : float
        the sweep's duration rule.
    options : SolverOptions
        for the exact runs.

    Returns
    -------
    float or None
        S [rad/s], or None when no frequency lifts a wheel.
    """
    y01 = check_real("y01", y01)
    y02 = y01 if y02 is None else check_real("y02", y02)
    omegas = frequency_grid() if omega is None else np.sort(as_omegas(omega))
    t_min = check_real("t_min", t_min, (0.0, False, MAX_T_END, True, "s"))
    periods = check_real("periods", periods, (0.0, False, 1e6, True, "-"))
    t_end = np.maximum(t_min, periods * 2.0 * np.pi / omegas)
    if t_end.max() > MAX_T_END:
        raise ValueError(
            f"`periods` = {periods:g} gives t_end = {t_end.max():.3g} s at omega = {omegas.min():g} rad/s, "
            f"over the limit of {MAX_T_END:g} s"
        )
    def run_lifts(idx: NDArray[np.intp]) -> NDArray[np.bool_]:
        runs = steady_peaks(vehicle, y01, y02, omegas[idx], t_end[idx], options=options)
        return runs.n_events > 0

    motion = _ContactMotion(vehicle, y01, y02, omegas)
    if not motion.trusted:  # the runs alone, in order, a few at a time
        for lo in range(0, omegas.size, 8):
            idx = np.arange(lo, min(omegas.size, lo + 8))
            hits = np.flatnonzero(run_lifts(idx))
            if hits.size:
                return float(omegas[idx[hits[0]]])
        return None
    maybe = np.flatnonzero(motion.may_lift())
    sure, horizon = motion.plan(maybe, t_end[maybe])
    last = int(np.argmax(sure)) if sure.any() else maybe.size  # S is at most the first sure frequency
    for lo in range(0, last, _BATCH):
        hi = min(last, lo + _BATCH)
        js = maybe[lo:hi]
        for j, verdict in zip(js, motion.lifts(js, horizon[lo:hi]), strict=True):
            if verdict < 0:  # too close to tell: the exact run decides
                verdict = int(run_lifts(np.array([j]))[0])
            if verdict:
                return float(omegas[j])
    return float(omegas[maybe[last]]) if last < maybe.size else None
