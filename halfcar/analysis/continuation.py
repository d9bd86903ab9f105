"""Continuation of a branch of period-n orbits in the road frequency.

Natural continuation (Newton at each new frequency from the secant
predictor) carries the branch across the grid; where it fails -- a fold, or
the sharp bend a grazing contact puts in the branch -- pseudo-arclength
continuation takes over: the frequency becomes an unknown, the predictor
steps along the branch's tangent and the corrector solves

    P^n(z; omega) - z = 0,      t . (u - u_pred) = 0,      u = (z / sigma, omega / sigma_omega),

with the exact monodromy for ``dP/dz`` and a finite difference for
``dP/domega``, until the branch runs forward past the trouble.  Stability
changes along the branch are located to ``OMEGA_TOL`` by Brent's method on
``|mu|_max - 1``; turning points (``d omega / ds = 0``) are reported as folds.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from .. import _kernels
from ..flow import ExactFlow, RunResult
from ..params import Road, VehicleParams
from ..solver import SolverOptions
from .orbits import ContactModes, PeriodicOrbit, Shooter, classify_multipliers, contact_orbit

__all__ = ["BIFURCATION_KINDS", "OMEGA_TOL", "Bifurcation", "BranchTracer"]

#: Names of the bifurcations a branch can meet, by the critical multiplier.
BIFURCATION_KINDS = {"flip": "period doubling", "fold": "fold", "torus": "torus"}
#: Frequency tolerance of located bifurcations [rad/s].
OMEGA_TOL = 1e-7
#: How far from the unit circle the largest multiplier may be next to a located stability change
#: before the orbits either side of it are checked for being one (10 OMEGA_TOL from it: seen within
#: 1e-4 at real ones; 0.05 to 1.6 where the solves had jumped between two orbits).
UNIT_CIRCLE_TOL = 1e-2
#: Most pseudo-arclength steps spent getting past one obstacle.
MAX_ARC_STEPS = 400


@dataclass(frozen=True)
class Bifurcation:
    """A located change of the steady response.

    Attributes
    ----------
    kind : str
        ``"grazing"`` (the orbit starts or stops lifting a wheel; the first
        is the steady onset), ``"period doubling"``, ``"fold"`` or ``"torus"``.
    omega : float
        where it happens [rad/s].
    period : int
        period of the orbit it happens to, in road periods.
    multiplier : complex
        the critical Floquet multiplier (NaN for grazing and for a fold found
        as a turning point of the branch).
    gain : bool
        True where the orbit gains stability as the branch is followed
        (e.g. a reverse period doubling), False where it loses it; for a
        grazing, True where the wheel stops lifting as omega rises.
    wheel : int or None
        for a grazing: the wheel (1 left, 2 right) whose tyre reaches the road there.
    """

    kind: str
    omega: float
    period: int
    multiplier: complex
    gain: bool = False
    wheel: int | None = None


def _nearest(states: dict[float, NDArray[np.float64]], omega: float) -> NDArray[np.float64]:
    """The state, of those found by frequency, at the frequency nearest ``omega``: a Newton start."""
    return states[min(states, key=lambda x: abs(x - omega))]


class BranchTracer:
    """Follows one branch of period-n orbits in omega over a shared exact flow.

    Parameters
    ----------
    flow : ExactFlow
        built for the road amplitudes and fast enough for the highest frequency.
    vehicle : VehicleParams
    y01, y02 : float
        road amplitudes [m].
    n : int
        period of the branch, in road periods.
    d_omega : float
        typical frequency step (the grid spacing) [rad/s]: the arclength unit.
    options : SolverOptions
    phase : float
        lag of the right road behind the left [rad] (as ``flow`` was built).
    """

    def __init__(self, flow: ExactFlow, vehicle: VehicleParams, y01: float, y02: float, n: int,
                 d_omega: float, options: SolverOptions, phase: float = 0.0):
        self.flow, self.vehicle, self.y01, self.y02, self.n = flow, vehicle, y01, y02, n
        self.phase = phase
        self.options = options
        self.sigma_omega = d_omega
        self.y_scale = max(y01, y02, 1e-4)
        self._monodromy: NDArray[np.float64] | None = None  # of the last orbit solved: a chord Jacobian
        self._modes: ContactModes | None = None

    # --- single orbits ------------------------------------------------------------------------

    def shooter(self, omega: float) -> Shooter:
        road = Road(self.y01, self.y02, omega, self.phase)
        return Shooter(self.flow, self.vehicle, road, 0.0, self.options)

    def solve(self, omega: float, guess: NDArray[np.float64], max_iter: int = 15,
              jacobian: NDArray[np.float64] | None = None) -> PeriodicOrbit | None:
        """The period-n orbit at ``omega`` from ``guess``, or None if Newton fails.

        ``jacobian``: a neighbouring orbit's monodromy for the first (chord) steps.
        """
        sh = self.shooter(omega)
        result = sh.newton(guess, self.n, max_iter=max_iter, jacobian=jacobian)
        if not result.converged:
            return None
        orbit = sh.orbit(result, self.n)
        if orbit.period != self.n:
            return None
        self._monodromy = orbit.monodromy
        return orbit

    def contact(self, omega: float) -> PeriodicOrbit | None:
        """The period-1 orbit at ``omega`` in closed form if both wheels stay down on it, else None."""
        if self.n != 1:
            return None
        if self._modes is None:
            self._modes = ContactModes(self.flow.systems.A[0])
        orbit = contact_orbit(self.shooter(omega), self._modes)
        if orbit is not None:
            self._monodromy = orbit.monodromy
        return orbit

    def _resolved(self, omega: float) -> bool:
        """Whether the shared flow's steps resolve ``omega``."""
        try:
            self.flow.level_for(omega)
        except ValueError:
            return False
        return True

    def sigma(self, omega: float) -> NDArray[np.float64]:
        """Scale of the state components: road amplitude for positions, times omega for rates."""
        return np.r_[np.full(4, self.y_scale), np.full(4, self.y_scale * max(omega, 1.0))]

    # --- natural continuation -------------------------------------------------------------------

    def step(self, omega: float, history: list[tuple[float, NDArray]],
             splits: tuple[int, ...] = (1, 2, 4)) -> PeriodicOrbit | None:
        """Continue from the last ``(omega, state)`` points to ``omega`` (secant predictor, then halving).

        ``splits``: the numbers of equal sub-steps tried in turn, until one reaches ``omega``.
        """
        w0 = history[-1][0]
        for split in splits:
            pts = list(history[-2:])
            orbit = None
            for k in range(1, split + 1):
                w = w0 + (omega - w0) * k / split
                if len(pts) >= 2:
                    (wa, za), (wb, zb) = pts[-2], pts[-1]
                    guess = zb + (zb - za) * (w - wb) / (wb - wa)
                else:
                    guess = pts[-1][1]
                orbit = self.solve(w, guess, jacobian=self._monodromy)
                if orbit is None and len(pts) >= 2:
                    orbit = self.solve(w, pts[-1][1])
                if orbit is None or not self._close(orbit.state, guess, w):
                    orbit = None
                    break
                pts.append((w, orbit.state))
            if orbit is not None:
                return orbit
        return None

    def same_sheet(self, history: list[tuple[float, NDArray]], orbit: PeriodicOrbit) -> bool:
        """Whether ``orbit`` continues the branch through ``history`` (not another orbit at its omega)."""
        if not history:
            return False
        w = orbit.road.omega
        if len(history) >= 2:
            (wa, za), (wb, zb) = history[-2], history[-1]
            guess = zb + (zb - za) * (w - wb) / (wb - wa)
        else:
            guess = history[-1][1]
        return self._close(orbit.state, guess, w)

    def _close(self, z: NDArray, guess: NDArray, omega: float) -> bool:
        """Newton stayed on the branch (did not jump to another orbit)."""
        return bool(np.max(np.abs(z - guess) / self.sigma(omega)) < 0.5)

    # --- pseudo-arclength ------------------------------------------------------------------------

    def _jacobian(self, z: NDArray, omega: float) -> tuple[NDArray, NDArray, NDArray, RunResult]:
        """``F = P^n(z) - z``, ``dF/dz``, ``dF/domega`` (finite difference) at (z, omega)."""
        sh = self.shooter(omega)
        out = sh.iterate(z, self.n, tangent=_kernels.TANGENT_MATRIX)
        h = 1e-7 * omega
        out_h = self.shooter(omega + h).iterate(z, self.n)
        F = out.final - z
        return F, out.tangent - np.eye(8), (out_h.final - out.final) / h, out

    def _tangent(self, z: NDArray, omega: float, previous: NDArray | None) -> NDArray | None:
        """Unit tangent of the branch in scaled variables, oriented like ``previous`` (or +omega)."""
        _, Jz, Jw, _ = self._jacobian(z, omega)
        s = self.sigma(omega)
        M = np.column_stack([Jz * s[None, :], Jw * self.sigma_omega])
        ref = previous if previous is not None else np.r_[np.zeros(8), 1.0]
        try:
            t = np.linalg.solve(np.vstack([M, ref]), np.r_[np.zeros(8), 1.0])
        except np.linalg.LinAlgError:
            return None
        t /= np.linalg.norm(t)
        return t if t @ ref > 0 else -t

    def _correct(self, u_pred: NDArray, t: NDArray, omega_ref: float) -> tuple[NDArray, float] | None:
        """Newton on the arclength system from ``u_pred``; (z, omega) or None."""
        s = self.sigma(omega_ref)
        u = u_pred.copy()
        for _ in range(12):
            z, w = u[:8] * s, u[8] * self.sigma_omega
            if not (np.all(np.isfinite(z)) and w > 0 and self._resolved(w * (1.0 + 1e-6))):
                return None  # the corrector wandered off: beyond the frequencies the flow can step
            F, Jz, Jw, _ = self._jacobian(z, w)
            if np.abs(F).max() <= 1e-10:
                return z, w
            M = np.vstack([np.column_stack([Jz * s[None, :], Jw * self.sigma_omega]), t])
            try:
                du = np.linalg.solve(M, -np.r_[F, t @ (u - u_pred)])
            except np.linalg.LinAlgError:
                return None
            u = u + du
        return None

    def arclength(self, z0: NDArray, omega0: float, omega_past: float, omega_min: float,
                  omega_max: float) -> tuple[list[PeriodicOrbit], list[int], list[Bifurcation], bool]:
        """Trace the branch from ``(z0, omega0)`` until it runs forward past ``omega_past``.

        Returns the orbits visited (in branch order), the indices ``k`` of
        those reached across a fold (between ``visited[k-1]`` and ``visited[k]``),
        the folds (turning points of omega along the branch, located) and
        whether it got past; it stops short when it leaves ``[omega_min,
        omega_max]``, or after :data:`MAX_ARC_STEPS`.
        """
        t = self._tangent(z0, omega0, None)
        if t is None:
            return [], [], [], False
        s_ref = self.sigma(omega0)
        u = np.r_[z0 / s_ref, omega0 / self.sigma_omega]
        ds, ds_min, ds_max = 0.25, 1e-5, 1.0
        visited: list[PeriodicOrbit] = []
        across: list[int] = []
        folds: list[Bifurcation] = []
        for _ in range(MAX_ARC_STEPS):
            step = self._arc_step(u, t, ds, s_ref, omega0)
            if step is None:
                ds *= 0.5
                if ds < ds_min:
                    return visited, across, folds, False
                continue
            orbit, t_new = step
            if (t_new[8] > 0) != (t[8] > 0):  # omega turned back: a fold inside this step
                across.append(len(visited))
                previous = visited[-1] if visited else None
                folds.append(self._fold(u, t, ds, s_ref, omega0, previous, orbit))
            u, t = np.r_[orbit.state / s_ref, orbit.road.omega / self.sigma_omega], t_new
            visited.append(orbit)
            w = orbit.road.omega
            if w > omega_past and t[8] > 0:
                return visited, across, folds, True
            if not omega_min <= w <= omega_max:
                return visited, across, folds, False
            ds = min(ds * 1.5, ds_max)
        return visited, across, folds, False

    def _arc_step(self, u: NDArray, t: NDArray, ds: float, s_ref: NDArray, omega0: float
                  ) -> tuple[PeriodicOrbit, NDArray] | None:
        """One predictor-corrector step of length ``ds``: the orbit reached and its tangent, or None."""
        found = self._correct(u + ds * t, t, omega0)
        if found is None:
            return None
        z, w = found
        orbit = self.solve(w, z, max_iter=3)
        t_new = None if orbit is None else self._tangent(orbit.state, w, t)
        u_new = np.r_[z / s_ref, w / self.sigma_omega]
        # The corrector may land on another sheet of the branch: accept a
        # point only near its predictor, with a tangent that barely turned.
        if t_new is None or np.linalg.norm(u_new - (u + ds * t)) > 0.3 * ds or abs(float(t_new @ t)) < 0.9:
            return None
        return orbit, t_new

    def _fold(self, u: NDArray, t: NDArray, ds: float, s_ref: NDArray, omega0: float,
              before: PeriodicOrbit | None, after: PeriodicOrbit) -> Bifurcation:
        """The turning point inside a step: ``d omega / ds = 0`` by regula falsi (Illinois) on the step.

        omega is stationary there, so an arclength error ``e`` moves it by ~e^2:
        a bracket of 1e-5 of the step locates it far below ``OMEGA_TOL``.
        """
        lo, hi = 0.0, ds
        f_lo = float(t[8])
        t_hi = self._tangent(after.state, after.road.omega, t)
        f_hi = float(t_hi[8]) if t_hi is not None else -f_lo
        best = after
        side = 0
        for _ in range(40):
            mid = (lo * f_hi - hi * f_lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
            if not lo < mid < hi:
                mid = 0.5 * (lo + hi)
            found = self._correct(u + mid * t, t, omega0)
            if found is None:
                break
            orbit = self.solve(found[1], found[0], max_iter=3)
            t_mid = None if orbit is None else self._tangent(orbit.state, found[1], t)
            if t_mid is None:
                break
            best = orbit
            f_mid = float(t_mid[8])
            if (f_mid > 0) == (f_lo > 0):
                lo, f_lo = mid, f_mid
                if side == -1:
                    f_hi *= 0.5
                side = -1
            else:
                hi, f_hi = mid, f_mid
                if side == 1:
                    f_lo *= 0.5
                side = 1
            if hi - lo < 1e-5 * ds or abs(f_mid) < 1e-9:
                break
        mu = best.multipliers[np.argmin(np.abs(best.multipliers - 1.0))]
        stable_before = before.stable if before is not None else not after.stable
        return Bifurcation(kind="fold", omega=float(best.road.omega), period=self.n, multiplier=complex(mu),
                           gain=bool(after.stable and not stable_before))

    # --- located changes along the branch ---------------------------------------------------------

    def _root_along(self, a: PeriodicOrbit, b: PeriodicOrbit, measure: Callable[[PeriodicOrbit], float]
                    ) -> tuple[float, dict[float, NDArray[np.float64]]] | None:
        """The root of ``measure(orbit)`` between two orbits of the branch, by Brent's method in omega.

        Each evaluation is a Newton solve from the nearest orbit found so far.
        Returns ``(root, states)`` -- ``states`` the orbits' states by omega, for
        a solve near the root -- or None if ``a`` and ``b`` do not bracket a root
        or the branch is lost on the way.
        """
        wa, wb = a.road.omega, b.road.omega
        if not measure(a) * measure(b) < 0:
            return None
        states = {wa: a.state, wb: b.state}

        def g(w: float) -> float:
            orbit = self.solve(w, _nearest(states, w))
            if orbit is None:
                raise ValueError("branch lost")
            states[w] = orbit.state
            return measure(orbit)

        try:
            root = scipy.optimize.brentq(g, min(wa, wb), max(wa, wb), xtol=OMEGA_TOL, rtol=1e-14)
        except ValueError:
            return None
        return root, states

    def locate_grazing(self, a: PeriodicOrbit, b: PeriodicOrbit, wheel: int) -> Bifurcation | None:
        """Where tyre ``wheel`` (0 or 1) starts or stops lifting between two orbits of the branch.

        The root of ``extension_i(omega) - x_Ti`` along the branch (the orbit's
        largest tyre extension against the static compression).  This is the
        grazing of the orbit as it is -- with the other wheel already in the
        air where it is -- not of the linear steady state.  None if the two
        orbits do not bracket it or the branch is lost on the way.
        """
        x_T = float(self.flow.x_T[wheel])

        def excess(orbit: PeriodicOrbit) -> float:
            return float(orbit.extension[wheel]) - x_T

        # The solves must not change the chord Jacobian the branch continues with: the
        # branch's orbits, and the attractor started from them, stay what they are without this search.
        chord = self._monodromy
        try:
            found = self._root_along(a, b, excess)
        finally:
            self._monodromy = chord
        if found is None:
            return None
        lifting_above = (excess(b) > 0) == (b.road.omega > a.road.omega)
        return Bifurcation(kind="grazing", omega=float(found[0]), period=self.n,
                           multiplier=complex(math.nan, math.nan), gain=not lifting_above, wheel=wheel + 1)

    # --- stability changes ---------------------------------------------------------------------

    def locate(self, a: PeriodicOrbit, b: PeriodicOrbit) -> Bifurcation | None:
        """The stability change between two orbits of the branch, located by Brent's method in omega.

        Only between orbits whose frequencies are close enough for Newton to
        connect them (natural continuation between neighbours).
        """
        def excess(orbit: PeriodicOrbit) -> float:
            return float(np.abs(orbit.multipliers).max()) - 1.0

        found = self._root_along(a, b, excess)
        if found is None:
            return None
        root, states = found
        unstable_side = b.road.omega if excess(b) > 0 else a.road.omega
        side = root + math.copysign(10 * OMEGA_TOL, unstable_side - root)
        orbit = self.solve(side, _nearest(states, side))
        if orbit is None:
            return None
        if abs(excess(orbit)) > UNIT_CIRCLE_TOL:
            # No multiplier on the unit circle at the root.  If the orbits on either side of it are
            # not one continuous orbit either, the solves jumped between two orbits (a stable and an
            # unstable one of the same period), which no bifurcation joins.
            other = 2 * root - side
            twin = self.solve(other, _nearest(states, other))
            if twin is None or np.max(np.abs(twin.state - orbit.state) / self.sigma(root)) > 1e-3:
                return None
        kind = classify_multipliers(orbit.multipliers)
        return Bifurcation(kind=BIFURCATION_KINDS.get(kind or "", "unknown"), omega=float(root),
                           period=self.n,
                           multiplier=complex(orbit.multipliers[0]), gain=bool(excess(a) > 0))

