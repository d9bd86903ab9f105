"""The linear steady state with both wheels on the road, and the frequency grid.

``X(omega) = (K - omega^2 M + i omega C)^-1 F y`` -- solved, never inverted --
is the exact steady state as long as no wheel leaves the road.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..model import matrices
from ..params import VehicleParams, check_int, check_real

__all__ = ["MAX_POINTS", "OMEGA_BOX", "LinearResponse", "as_omegas", "frequency_grid", "linear_response"]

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
    arr = np.atleast_1d(np.asarray(omega, dtype=float))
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
        ``q(t) = Im(X exp(i omega t))`` for the road ``y0i sin(omega t)``.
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
    X = np.linalg.solve(dynamic, np.broadcast_to(force.astype(complex), (len(omegas), 4))[..., None])[..., 0]
    tyre = X[:, 2:] - road
    return LinearResponse(omega=omegas, X=X, tyre=tyre, y01=y01, y02=y02)
