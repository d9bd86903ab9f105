"""Eq. 13: the vehicle speed at which a road of wavelength ``T`` excites ``omega``.

Resonances of the body and the speeds that meet them (Fig. 8), and the
speed bands in which a response ratio exceeds a threshold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize
from numpy.typing import ArrayLike, NDArray

from ..model import matrices, undamped_eigen
from ..params import VehicleParams, check_real
from .linear import OMEGA_BOX, UndampedModes, as_omegas, clustered_at, linear_response

__all__ = ["WAVELENGTHS", "Resonances", "SpeedBands", "body_speed_bands", "exceedance_bands", "resonances",
           "speed_bands", "vehicle_speed"]

#: Road wavelengths of eq. 14 [m].
WAVELENGTHS = (1.0, 2.0, 4.0, 6.0, 8.0, 16.0, 20.0)


def as_wavelengths(wavelengths: ArrayLike) -> NDArray[np.float64]:
    """``wavelengths`` as a 1-D array of finite lengths > 0 [m], or a ValueError saying what is wrong."""
    try:
        T = np.atleast_1d(np.asarray(wavelengths, dtype=float))
    except (TypeError, ValueError):
        raise ValueError(f"`wavelengths` must be road wavelengths in m, got {wavelengths!r}") from None
    if T.ndim != 1 or T.size == 0:
        raise ValueError(f"`wavelengths` must be a number or a 1-D list of them [m], got shape {T.shape}")
    if not (np.all(np.isfinite(T)) and np.all(T > 0)):
        raise ValueError(f"`wavelengths` must be finite and > 0 [m], got {T.tolist()}")
    return T


def vehicle_speed(omega: ArrayLike, wavelength: ArrayLike) -> NDArray[np.float64]:
    """Eq. 13: speed ``v = 3.6 T omega / (2 pi)`` [km/h] at which wavelength ``T`` [m] excites ``omega``.

    Broadcasts ``omega`` against ``wavelength``.
    """
    w = np.asarray(omega, dtype=float)
    T = np.asarray(wavelength, dtype=float)
    if not (np.all(np.isfinite(w)) and np.all(w > 0)):
        raise ValueError("`omega` must be finite and > 0 [rad/s]")
    if not (np.all(np.isfinite(T)) and np.all(T > 0)):
        raise ValueError("`wavelength` must be finite and > 0 [m]")
    return 3.6 * T * w / (2.0 * math.pi)


@dataclass(frozen=True)
class Resonances:
    """Resonances of the body and the speeds that meet them (Fig. 8).

    Attributes
    ----------
    natural : ndarray, shape (4,)
        undamped natural frequencies, tyres on the road [rad/s].
    body_peaks : ndarray, shape (r,)
        frequencies of the local maxima of the linear body response ``|x/y0|`` [rad/s];
        without damping, the natural frequencies whose modes the road drives in ``x``.
    body_peak_ratio : ndarray, shape (r,)
        ``|x/y0|`` at each of them [-] (``inf`` without damping).
    wavelengths : ndarray, shape (w,)
        road wavelengths [m].
    speeds : ndarray, shape (r, w)
        eq. 13 speed of each body peak on each wavelength [km/h].
    """

    natural: NDArray[np.float64]
    body_peaks: NDArray[np.float64]
    body_peak_ratio: NDArray[np.float64]
    wavelengths: NDArray[np.float64]
    speeds: NDArray[np.float64]


def resonances(
    vehicle: VehicleParams,
    wavelengths: ArrayLike = WAVELENGTHS,
    omega_max: float = 200.0,
) -> Resonances:
    """Body-response peaks (equal road under both wheels) and their speeds on each wavelength.

    The peaks are bracketed on a fine grid (clustered at the natural
    frequencies) and polished by Brent's method on the exact ``|x/y0|``.  An undamped car (``c = 0``)
    has an unbounded peak at every natural frequency whose mode the equal
    road drives in the body bounce: those, with ``|x/y0| = inf``.
    """
    omega_max = check_real("omega_max", omega_max, OMEGA_BOX)
    T = as_wavelengths(wavelengths)
    mats = matrices(vehicle)
    modes = UndampedModes(*undamped_eigen(mats))
    natural = np.sqrt(modes.omega2)  # natural_frequencies(vehicle), from the same eigen-solve
    if not mats.C.any():
        drives_body = modes.excited(mats.F @ np.ones(2))[0]
        body_peaks = natural[drives_body & (natural > 0) & (natural <= omega_max)]
        return Resonances(natural=natural, body_peaks=body_peaks,
                          body_peak_ratio=np.full(body_peaks.size, np.inf), wavelengths=T,
                          speeds=vehicle_speed(body_peaks[:, None], T[None, :]))
    grid = np.union1d(np.geomspace(0.05, omega_max, 4000), clustered_at(natural, 0.05, omega_max))
    body = linear_response(vehicle, grid).amplitude[:, 0]
    idx = np.flatnonzero((body[1:-1] > body[:-2]) & (body[1:-1] >= body[2:])) + 1
    peaks, ratios = [], []
    for i in idx:
        # Brent's method inside the grid's own bracket (the middle point is the highest of the three).
        res = scipy.optimize.minimize_scalar(
            lambda w: -linear_response(vehicle, [w]).amplitude[0, 0],
            bracket=(grid[i - 1], grid[i], grid[i + 1]), method="brent", tol=1e-12,
        )
        top = _polish_peak(mats, float(res.x), float(grid[i - 1]), float(grid[i + 1]))
        peaks.append(top)
        ratios.append(max(-res.fun, float(linear_response(vehicle, [top]).amplitude[0, 0])))
    body_peaks = np.array(peaks)
    speeds = vehicle_speed(body_peaks[:, None], T[None, :]) if body_peaks.size else np.zeros((0, T.size))
    return Resonances(natural=natural, body_peaks=body_peaks,
                      body_peak_ratio=np.array(ratios), wavelengths=T, speeds=speeds)


def _polish_peak(mats, w: float, lo: float, hi: float) -> float:
    """The body peak near ``w`` as the root of ``d|x|^2/domega`` (exact derivative), to a few ulps.

    A peak is flat to first order: minimising ``|x|`` locates it only to
    ~sqrt(eps) of its width, which for very light damping (c = 1e-6 N s/m:
    a width of ~1e-8 rad/s) leaves the ratio 1e-5 low.  The derivative of
    ``|X_0|^2`` with ``dX/domega = Z^-1 (2 omega M - i C) X``, ``Z = K -
    omega^2 M + i omega C``, changes sign there and Brent's root finder
    brackets that to rounding.  Returns ``w`` unchanged if no sign change
    is found within ``[lo, hi]``.
    """
    force = mats.F @ np.ones(2)

    def slope(x: float) -> float:
        Z = mats.K - x * x * mats.M + 1j * x * mats.C
        X = np.linalg.solve(Z, force)
        dX = np.linalg.solve(Z, (2.0 * x * mats.M - 1j * mats.C) @ X)
        return 2.0 * float(np.real(np.conj(X[0]) * dX[0]))

    delta = 1e-12 * w
    while delta < hi - lo:
        a, b = max(lo, w - delta), min(hi, w + delta)
        if slope(a) > 0.0 > slope(b):
            return float(scipy.optimize.brentq(slope, a, b, xtol=4e-16 * w, rtol=4 * np.finfo(float).eps))
        delta *= 8.0
    return w


@dataclass(frozen=True)
class SpeedBands:
    """Frequency bands where a response ratio exceeds a threshold, and their speeds.

    Attributes
    ----------
    threshold : float
        the response ratio that must not be exceeded [-].
    omega : ndarray, shape (k, 2)
        [start, end] of each band [rad/s]: crossings interpolated linearly on a
        given grid (:func:`speed_bands`), or exact (:func:`body_speed_bands`).
    wavelengths : ndarray, shape (w,)
        road wavelengths [m].
    speeds : ndarray, shape (w, k, 2)
        eq. 13 speed range of each band on each wavelength [km/h].
    """

    threshold: float
    omega: NDArray[np.float64]
    wavelengths: NDArray[np.float64]
    speeds: NDArray[np.float64]

    def rows(self) -> list[tuple[float, float, float]]:
        """``(wavelength [m], v_from [km/h], v_to [km/h])`` for every band, by wavelength."""
        return [(float(T), float(lo), float(hi))
                for T, bands in zip(self.wavelengths, self.speeds, strict=True) for lo, hi in bands]


def _bands(threshold: float, omega: NDArray[np.float64], T: NDArray[np.float64]) -> SpeedBands:
    """:class:`SpeedBands` of frequency bands ``omega`` (k, 2) on wavelengths ``T``: eq. 13 for each
    edge (an edge at 0 rad/s, below :func:`vehicle_speed`'s domain, is 0 km/h)."""
    speeds = 3.6 * T[:, None, None] * omega[None] / (2.0 * math.pi)
    return SpeedBands(threshold=threshold, omega=omega, wavelengths=T, speeds=speeds)


def exceedance_bands(omega: NDArray[np.float64], values: NDArray[np.float64], threshold: float) -> NDArray:
    """``[start, end]`` of every run of ``values > threshold`` on the grid ``omega``, shape (k, 2).

    Band edges are interpolated linearly between grid points; a band touching
    an end of the grid ends there.  Next to an infinite value (an undamped
    pole) the edge is the neighbouring grid point: the band errs wide.
    """
    above = values > threshold
    bands = []
    i, n = 0, len(omega)
    while i < n:
        if not above[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and above[j + 1]:
            j += 1
        lo = omega[i]
        if i > 0:
            lo = np.interp(threshold, [values[i - 1], values[i]], [omega[i - 1], omega[i]])
        hi = omega[j]
        if j < n - 1:
            hi = np.interp(threshold, [values[j + 1], values[j]], [omega[j + 1], omega[j]])
        bands.append((lo, hi))
        i = j + 1
    return np.array(bands, dtype=float).reshape(-1, 2)


def speed_bands(
    omega: ArrayLike,
    ratio: ArrayLike,
    threshold: float,
    wavelengths: ArrayLike = WAVELENGTHS,
) -> SpeedBands:
    """Bands of ``omega`` where ``ratio(omega) > threshold``, as speeds on each wavelength.

    Parameters
    ----------
    omega : array_like, shape (n,)
        increasing road frequencies [rad/s].
    ratio : array_like, shape (n,)
        a response ratio on that grid, e.g. ``|x| / y0`` [-]; ``inf`` on an
        undamped car's natural frequency.
    threshold : float
        the ratio not to exceed [-], > 0.
    wavelengths : array_like
        road wavelengths [m].
    """
    w = as_omegas(omega)
    r = np.asarray(ratio, dtype=float)
    if r.shape != w.shape or np.any(np.isnan(r)) or np.any(r == -np.inf):
        raise ValueError("`ratio` must be numbers (+inf allowed: an undamped pole) in the shape of `omega`")
    if np.any(np.diff(w) <= 0):
        raise ValueError("`omega` must be strictly increasing")
    threshold = check_real("threshold", threshold, (0.0, False, 1e6, True, "-"))
    return _bands(threshold, exceedance_bands(w, r, threshold), as_wavelengths(wavelengths))


def body_speed_bands(
    vehicle: VehicleParams,
    threshold: float,
    wavelengths: ArrayLike = WAVELENGTHS,
    omega_max: float = 200.0,
) -> SpeedBands:
    """The exact bands where the linear body response ``|x/y0|`` (equal road) exceeds ``threshold``.

    Unlike :func:`speed_bands` on a grid, no band is stepped over: a lightly
    damped peak narrower than any even grid is found through the exact
    peaks of :func:`resonances` (every local maximum up to ``omega_max``),
    the response is scanned on a grid clustered at the natural frequencies
    with those peaks in it, and each crossing of the threshold is polished
    by Brent's method on the exact response.  As omega goes to 0 the body
    follows the road (``|x/y0| -> 1``): with a threshold below 1 the first
    band starts at 0 rad/s (speed 0).  An undamped car's poles are inside
    their bands (``|x/y0| = inf`` there).

    Parameters
    ----------
    vehicle : VehicleParams
    threshold : float
        the ratio ``|x/y0|`` not to exceed [-], > 0.
    wavelengths : array_like
        road wavelengths [m].
    omega_max : float
        the highest frequency considered [rad/s]; a band still open there ends there.
    """
    threshold = check_real("threshold", threshold, (0.0, False, 1e6, True, "-"))
    T = as_wavelengths(wavelengths)
    res = resonances(vehicle, T, omega_max)
    grid = np.union1d(np.geomspace(1e-3, omega_max, 4000), clustered_at(res.natural, 1e-3, omega_max))
    grid = np.union1d(grid, res.body_peaks)
    undamped = not matrices(vehicle).C.any()
    if undamped:  # singular at every natural frequency: not evaluated there
        grid = grid[~np.isin(grid, np.setdiff1d(res.natural, res.body_peaks))]
    pole = np.isin(grid, res.body_peaks) if undamped else np.zeros(grid.size, dtype=bool)

    def excess(w: float) -> float:
        return float(linear_response(vehicle, [w]).amplitude[0, 0]) - threshold

    values = np.full(grid.size, np.inf)  # an undamped pole: |x/y0| = inf
    values[~pole] = linear_response(vehicle, grid[~pole]).amplitude[:, 0] - threshold
    above = values > 0.0
    edges = []
    for i in np.flatnonzero(above[1:] != above[:-1]):
        lo, hi = float(grid[i]), float(grid[i + 1])
        # next to an undamped pole: a finite (huge) value 1e-13 of it away; the edge is the pole if still
        # below the threshold there
        lo, hi = lo * (1.0 + 1e-13) if pole[i] else lo, hi * (1.0 - 1e-13) if pole[i + 1] else hi
        a, b = excess(lo), excess(hi)
        if (a > 0.0) == (b > 0.0):
            edges.append(float(grid[i] if pole[i] else grid[i + 1]))
            continue
        edges.append(float(scipy.optimize.brentq(excess, lo, hi, xtol=1e-12 * hi,
                                                 rtol=4 * np.finfo(float).eps)))
    if above[0]:  # |x/y0| -> 1 > threshold as omega -> 0
        edges.insert(0, 0.0)
    if above[-1]:
        edges.append(float(omega_max))
    return _bands(threshold, np.array(edges, dtype=float).reshape(-1, 2), T)
