"""The linear steady state with both wheels on the road, and the frequency grid.

``X(omega) = (K - omega^2 M + i omega C)^-1 F y`` -- solved, never inverted --
is the exact steady state as long as no wheel leaves the road.  Without
damping (``c = 0``) it is unbounded at a natural frequency that the road
excites; there it is ``inf``, not the rounding noise of a singular solve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..model import matrices, undamped_eigen
from ..params import VehicleParams, check_int, check_real

__all__ = [
    "MAX_POINTS",
    "OMEGA_BOX",
    "LinearResponse",
    "UndampedModes",
    "as_omegas",
    "clustered_at",
    "frequency_grid",
    "linear_response",
]

#: Most frequencies in one sweep or curve.
MAX_POINTS = 100_000
#: Accepted road frequencies: (lower, inclusive, upper, inclusive, unit).
OMEGA_BOX = (0.0, False, 1e4, True, "rad/s")


def frequency_grid(
    omega_min: float = 1.0, omega_max: float = 100.0, points: int = 400
) -> NDArray[np.float64]:
    """Validated, equally spaced road frequencies [rad/s].

    Raises
    ------
    ValueError
        non-finite or non-positive bounds, ``omega_max <= omega_min``, or
        ``points`` outside [2, MAX_POINTS].
    """
    lo = check_real("omega_min", omega_min, OMEGA_BOX)
    hi = check_real("omega_max", omega_max, OMEGA_BOX)
    n = check_int("points", points, 2, MAX_POINTS)
    if hi <= lo:
        raise ValueError(f"`omega_max` must be > `omega_min` = {lo:g} [rad/s], got {hi!r}")
    return np.linspace(lo, hi, n)


def as_omegas(omega: ArrayLike) -> NDArray[np.float64]:
    """``omega`` as a 1-D array of frequencies in (0, OMEGA_BOX max] [rad/s], or a ValueError naming it."""
    try:
        arr = np.atleast_1d(np.asarray(omega, dtype=float))
    except (TypeError, ValueError):
        raise ValueError(f"`omega` must be road frequencies in rad/s, got {str(omega)[:40]!r}") from None
    if arr.ndim != 1 or not 1 <= arr.size <= MAX_POINTS:
        raise ValueError(f"`omega` must be a 1-D array of 1 to {MAX_POINTS} frequencies")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0) or np.any(arr > OMEGA_BOX[2]):
        raise ValueError(f"`omega` must be finite and in (0, {OMEGA_BOX[2]:g}] [rad/s]")
    return arr


@dataclass(frozen=True)
class LinearResponse:
    """Steady-state response with both wheels on the road.

    Attributes
    ----------
    omega : ndarray, shape (n,)
        road frequencies [rad/s].
    X : ndarray of complex, shape (n, 4)
        complex amplitudes of ``x`` [m], ``phi`` [rad], ``x1``, ``x2`` [m]:
        ``q(t) = Im(X exp(i omega t))`` for the road ``y0i sin(omega t)``;
        ``inf`` where an undamped car is at a natural frequency that the road
        excites in that coordinate (the steady state is unbounded).
    tyre : ndarray of complex, shape (n, 2)
        complex amplitudes of the tyre deflections ``x_i - x_ri`` [m].
    y01, y02 : float
        road amplitudes the response is for [m].
    """

    omega: NDArray[np.float64]
    X: NDArray[np.complex128]
    tyre: NDArray[np.complex128]
    y01: float
    y02: float

    @property
    def amplitude(self) -> NDArray[np.float64]:
        """``|X|``, shape (n, 4) [m, rad, m, m]."""
        return np.abs(self.X)


def linear_response(
    vehicle: VehicleParams, omega: ArrayLike, y01: float = 1.0, y02: float = 1.0, phase: float = 0.0
) -> LinearResponse:
    """Exact linear steady state ``(K - omega^2 M + i omega C) X = F y`` (both tyres down).

    Parameters
    ----------
    vehicle : VehicleParams
    omega : array_like
        road frequencies [rad/s].
    y01, y02 : float
        road amplitudes [m]; the default 1 gives the transfer functions per metre.
    phase : float
        lag of the right road behind the left [rad]: ``x_r2 = y02 sin(omega t - phase)``.
    """
    omegas = as_omegas(omega)
    y01 = check_real("y01", y01, (0.0, True, 1e3, True, "m"))
    y02 = check_real("y02", y02, (0.0, True, 1e3, True, "m"))
    phase = check_real("phase", phase)
    mats = matrices(vehicle)
    w = omegas[:, None, None]
    dynamic = mats.K[None] - w**2 * mats.M[None] + 1j * w * mats.C[None]
    road = np.array([y01, y02 * np.exp(-1j * phase)])
    force = mats.F @ road
    rhs = np.broadcast_to(force.astype(complex), (len(omegas), 4))[..., None]
    X = np.linalg.solve(dynamic, rhs)[..., 0]
    if not mats.C.any():  # undamped: on a natural frequency the solve is singular, the modal sum is not
        modes = UndampedModes(*undamped_eigen(mats))
        near = modes.near(omegas)
        on_mode = near.any(axis=1)
        X[on_mode] = modes.response(omegas[on_mode], force, near[on_mode])
    tyre = X[:, 2:] - road
    return LinearResponse(omega=omegas, X=X, tyre=tyre, y01=y01, y02=y02)


#: Relative size, against the stiffest mode's ``omega^2``, of the rounding floor of ``omega^2 - omega_j^2``.
ROUNDING_FLOOR = 64 * np.finfo(float).eps
#: A modal force or shape entry below this fraction of the largest is a zero of exact arithmetic.
MODAL_ZERO = 1e-9


def clustered_at(natural: NDArray[np.float64], lo: float, hi: float) -> NDArray[np.float64]:
    """Frequencies at each natural frequency and 1e-7 to 1e-2 of it either side, inside ``(lo, hi)``.

    Joined to a grid, they resolve what an even grid steps over: a lightly
    damped peak, and the dip between two close ones, are narrower than its
    spacing.
    """
    offsets = np.geomspace(1e-7, 1e-2, 11)
    near = np.outer(natural, 1.0 + np.concatenate([-offsets, [0.0], offsets])).ravel()
    return near[(near > lo) & (near < hi)]


@dataclass(frozen=True)
class UndampedModes:
    """Modes of ``K v = omega^2 M v`` (tyres on the road), mass-normalised: ``V^T M V = I``.

    Attributes
    ----------
    omega2 : ndarray, shape (4,)
        squared natural frequencies, ascending [rad^2/s^2].
    shapes : ndarray, shape (4, 4)
        column ``j`` is mode ``j`` in ``x, phi, x1, x2``.
    """

    omega2: NDArray[np.float64]
    shapes: NDArray[np.float64]

    def near(self, omegas: NDArray[np.float64]) -> NDArray[np.bool_]:
        """shape (n, 4): ``omega^2`` within the rounding floor of each ``omega_j^2``.

        There the dynamic stiffness is singular to working precision.
        """
        return np.abs(omegas[:, None] ** 2 - self.omega2[None, :]) <= ROUNDING_FLOOR * self.omega2.max()

    def driven(self, force: NDArray) -> NDArray[np.bool_]:
        """shape (4,): the modes the force drives (modal force not a zero of exact arithmetic)."""
        drive = np.abs(self.shapes.T @ force)
        return drive > MODAL_ZERO * max(float(drive.max()), np.finfo(float).tiny)

    def moves(self) -> NDArray[np.bool_]:
        """shape (4, 4): the mode shape entries that are not zeros of exact arithmetic."""
        size = np.abs(self.shapes)
        return size > MODAL_ZERO * size.max(axis=0, keepdims=True)

    def excited(self, force: NDArray) -> NDArray[np.bool_]:
        """shape (4, 4): ``[i, j]`` True where the road force ``F y`` drives mode ``j`` in coordinate i."""
        return self.moves() & self.driven(force)[None, :]

    def response(self, omegas: NDArray[np.float64], force: NDArray,
                 near: NDArray[np.bool_]) -> NDArray[np.complex128]:
        """Steady state ``X``, shape (n, 4), of ``M X'' + K X = force e^{i omega t}`` by the modal sum.

        Used on the natural frequencies, where the direct solve is singular
        (elsewhere the solve is the more accurate: the modal sum carries the
        eigenvalues' rounding into every ``omega_j^2 - omega^2``).

        ``X = sum_j v_j (v_j^T force) / (omega_j^2 - omega^2)``, with the modal
        forces and shape entries that vanish in exact arithmetic (a symmetric
        car's roll modes under an equal road) set to zero, so that rounding
        near a natural frequency does not excite them; ``inf`` where a driven
        mode is on its natural frequency (``near``: :meth:`near` of ``omegas``)
        and moves that coordinate: the response is unbounded there.
        """
        driven, moves = self.driven(force), self.moves()
        modal = np.where(driven, self.shapes.T @ force, 0.0)
        gap = np.where(near, 1.0, self.omega2[None, :] - omegas[:, None] ** 2)
        gain = np.where(near, 0.0, modal[None, :] / gap)
        X = gain @ np.where(moves, self.shapes, 0.0).T
        unbounded = (near & driven[None, :]).astype(np.int64) @ moves.T.astype(np.int64) > 0
        X[unbounded] = np.inf
        return X
