"""Frequency-domain analysis: linear FRF, nonlinear sweep, lift-off onset, speeds.

* :func:`linear_response` -- the exact steady state with all wheels on the
  road, ``X(omega) = (K - omega^2 M + i omega C)^-1 F y``, solved, never inverted.
* :func:`sweep` -- the paper's frequency response with separation: per
  frequency a time response from rest over ``t_end = max(t_min, periods 2 pi/omega)``
  and the peak ``|q|`` over its second half, next to the linear one.
* :func:`liftoff_onset` -- the smallest equal road amplitude at which a wheel
  leaves the road in the linear steady state, ``y0* = min_i x_Ti / |H_i - 1|``.
* :func:`vehicle_speed`, :func:`resonances` -- eq. 13: the speed at which a
  road of wavelength ``T`` excites the frequency ``omega``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import scipy.optimize
from numpy.typing import ArrayLike, NDArray

from .model import matrices, natural_frequencies
from .params import VehicleParams, check_int, check_real
from .solver import DEFAULT_OPTIONS, MAX_T_END, SolverOptions, steady_peaks

__all__ = [
    "MAX_POINTS",
    "WAVELENGTHS",
    "LinearResponse",
    "OnsetResult",
    "Resonances",
    "SpeedBands",
    "SweepResult",
    "frequency_grid",
    "liftoff_onset",
    "linear_response",
    "resonances",
    "speed_bands",
    "sweep",
    "vehicle_speed",
]

#: Road wavelengths of eq. 14 [m].
WAVELENGTHS = (1.0, 2.0, 4.0, 6.0, 8.0, 16.0, 20.0)
#: Most frequencies in one sweep or curve.
MAX_POINTS = 100_000
_OMEGA_BOX = (0.0, False, 1e4, True, "rad/s")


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
    lo = check_real("omega_min", omega_min, _OMEGA_BOX)
    hi = check_real("omega_max", omega_max, _OMEGA_BOX)
    n = check_int("points", points, 2, MAX_POINTS)
    if hi <= lo:
        raise ValueError(f"`omega_max` must be > `omega_min` = {lo:g} [rad/s], got {hi!r}")
    return np.linspace(lo, hi, n)


def _as_omegas(omega: ArrayLike) -> NDArray[np.float64]:
    arr = np.atleast_1d(np.asarray(omega, dtype=float))
    if arr.ndim != 1 or not 1 <= arr.size <= MAX_POINTS:
        raise ValueError(f"`omega` must be a 1-D array of 1 to {MAX_POINTS} frequencies")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0) or np.any(arr > _OMEGA_BOX[2]):
        raise ValueError(f"`omega` must be finite and in (0, {_OMEGA_BOX[2]:g}] [rad/s]")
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
    vehicle: VehicleParams, omega: ArrayLike, y01: float = 1.0, y02: float = 1.0
) -> LinearResponse:
    """Exact linear steady state ``(K - omega^2 M + i omega C) X = F y`` (both tyres down).

    Parameters
    ----------
    vehicle : VehicleParams
    omega : array_like
        road frequencies [rad/s].
    y01, y02 : float
        road amplitudes [m]; the default 1 gives the transfer functions per metre.
    """
    omegas = _as_omegas(omega)
    y01 = check_real("y01", y01, (0.0, True, 1e3, True, "m"))
    y02 = check_real("y02", y02, (0.0, True, 1e3, True, "m"))
    mats = matrices(vehicle)
    w = omegas[:, None, None]
    dynamic = mats.K[None] - w**2 * mats.M[None] + 1j * w * mats.C[None]
    force = mats.F @ np.array([y01, y02])
    X = np.linalg.solve(dynamic, np.broadcast_to(force.astype(complex), (len(omegas), 4))[..., None])[..., 0]
    tyre = X[:, 2:] - np.array([y01, y02])
    return LinearResponse(omega=omegas, X=X, tyre=tyre, y01=y01, y02=y02)


@dataclass(frozen=True)
class SweepResult:
    """Frequency response without and with wheel-road separation.

    Attributes
    ----------
    omega : ndarray, shape (n,)
        road frequencies [rad/s].
    linear : ndarray, shape (n, 4)
        linear steady-state amplitudes of ``x, phi, x1, x2`` [m, rad, m, m].
    separation : ndarray, shape (n, 4)
        peak ``|q|`` over the second half of each simulation, separation
        allowed [m, rad, m, m].
    airborne : ndarray, shape (n, 2)
        fraction of that window each wheel is in the air [-].
    n_events : ndarray of int, shape (n,)
        contact switches per simulation.
    n_steps : ndarray of int, shape (n,)
        exact propagation steps per simulation.
    t_end : ndarray, shape (n,)
        simulated duration per frequency [s].
    y01, y02 : float
        road amplitudes [m].
    t_min, periods : float
        the duration rule ``t_end = max(t_min, periods 2 pi / omega)``.
    initial : str
        ``"rest"`` (the paper) or ``"steady"``.
    compute_seconds : float
        wall time of the computation alone [s].
    """

    omega: NDArray[np.float64]
    linear: NDArray[np.float64]
    separation: NDArray[np.float64]
    airborne: NDArray[np.float64]
    n_events: NDArray[np.int64]
    n_steps: NDArray[np.int64]
    t_end: NDArray[np.float64]
    y01: float
    y02: float
    t_min: float
    periods: float
    initial: str
    compute_seconds: float

    @property
    def separates(self) -> NDArray[np.bool_]:
        """Whether any wheel leaves the road at each frequency, shape (n,)."""
        return self.n_events > 0

    @property
    def separation_omega(self) -> float | None:
        """The separation point S: the first frequency at which a wheel leaves the road [rad/s]."""
        hits = np.flatnonzero(self.separates)
        return float(self.omega[hits[0]]) if hits.size else None

    def columns(self) -> dict[str, NDArray[np.float64]]:
        """CLI/CSV columns: omega, ``*_linear``, ``*_separation``, airborne1, airborne2."""
        cols: dict[str, NDArray[np.float64]] = {"omega": self.omega}
        names = ("x", "phi", "x1", "x2")
        for i, name in enumerate(names):
            cols[f"{name}_linear"] = self.linear[:, i]
        for i, name in enumerate(names):
            cols[f"{name}_separation"] = self.separation[:, i]
        cols["airborne1"] = self.airborne[:, 0]
        cols["airborne2"] = self.airborne[:, 1]
        return cols


def sweep(
    vehicle: VehicleParams,
    y01: float,
    y02: float | None = None,
    omega: ArrayLike | None = None,
    *,
    t_min: float = 6.0,
    periods: float = 20.0,
    initial: str = "rest",
    options: SolverOptions = DEFAULT_OPTIONS,
) -> SweepResult:
    """Frequency response with wheel-road separation (Figs. 9-12 of the paper).

    For each ``omega`` the half-car starts at rest in static equilibrium (or
    on its linear steady orbit, ``initial="steady"``) and is simulated
    exactly over ``[0, t_end]``, ``t_end = max(t_min, periods 2 pi / omega)``;
    the amplitude is the peak ``|q|`` over ``[t_end/2, t_end]``, located
    exactly between samples.  All frequencies run in one compiled call.

    Parameters
    ----------
    vehicle : VehicleParams
    y01 : float
        left road amplitude [m].
    y02 : float, optional
        right road amplitude [m]; defaults to ``y01``.
    omega : array_like, optional
        road frequencies [rad/s]; default :func:`frequency_grid` (1-100 rad/s, 400 points).
    t_min : float
        shortest simulated duration [s].
    periods : float
        number of road periods simulated at least.
    initial : {"rest", "steady"}
    options : SolverOptions

    Returns
    -------
    SweepResult
    """
    y01 = check_real("y01", y01)
    y02 = y01 if y02 is None else check_real("y02", y02)
    omegas = frequency_grid() if omega is None else _as_omegas(omega)
    t_min = check_real("t_min", t_min, (0.0, False, MAX_T_END, True, "s"))
    periods = check_real("periods", periods, (0.0, False, 1e6, True, "-"))
    start = time.perf_counter()
    t_end = np.maximum(t_min, periods * 2.0 * np.pi / omegas)
    if t_end.max() > MAX_T_END:
        raise ValueError(
            f"`periods` = {periods:g} gives t_end = {t_end.max():.3g} s at omega = {omegas.min():g} rad/s, "
            f"over the limit of {MAX_T_END:g} s"
        )
    peaks = steady_peaks(vehicle, y01, y02, omegas, t_end, initial=initial, options=options)
    lin = linear_response(vehicle, omegas, y01, y02)
    elapsed = time.perf_counter() - start
    return SweepResult(
        omega=omegas, linear=lin.amplitude, separation=peaks.peaks, airborne=peaks.airborne,
        n_events=peaks.n_events, n_steps=peaks.n_steps, t_end=t_end, y01=y01, y02=y02,
        t_min=t_min, periods=periods, initial=initial, compute_seconds=elapsed,
    )


@dataclass(frozen=True)
class OnsetResult:
    """Lift-off onset amplitude from the linear steady state.

    Attributes
    ----------
    omega : ndarray, shape (n,)
        road frequencies [rad/s].
    per_wheel : ndarray, shape (n, 2)
        equal road amplitude at which the left / right tyre deflection
        amplitude reaches its static compression ``x_Ti`` [m].
    y0_onset : ndarray, shape (n,)
        the smaller of the two: below it no wheel leaves the road [m].
    first_wheel : ndarray of int, shape (n,)
        which wheel leaves first, 1 (left) or 2 (right).
    """

    omega: NDArray[np.float64]
    per_wheel: NDArray[np.float64]
    y0_onset: NDArray[np.float64]
    first_wheel: NDArray[np.int64]

    def columns(self) -> dict[str, NDArray]:
        """CLI/CSV columns: omega, y0_onset, first_wheel."""
        return {"omega": self.omega, "y0_onset": self.y0_onset, "first_wheel": self.first_wheel}


def liftoff_onset(vehicle: VehicleParams, omega: ArrayLike) -> OnsetResult:
    """Smallest equal road amplitude at which a wheel leaves the road (linear steady state).

    In contact the tyre deflection is ``y0 |H_i(omega) - 1|`` in amplitude,
    with ``H_i`` the wheel's transfer function per metre of (equal) road; the
    wheel lifts when it reaches the static compression ``x_Ti``.  Exact for
    the steady state; a transient from rest can lift a wheel slightly earlier.
    """
    lin = linear_response(vehicle, omega, 1.0, 1.0)
    x_T = np.array(vehicle.static_compressions)
    with np.errstate(divide="ignore"):
        per_wheel = x_T / np.abs(lin.tyre)
    first = np.argmin(per_wheel, axis=1)
    return OnsetResult(
        omega=lin.omega, per_wheel=per_wheel, y0_onset=per_wheel[np.arange(len(first)), first],
        first_wheel=(first + 1).astype(np.int64),
    )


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
        frequencies of the local maxima of the linear body response ``|x/y0|`` [rad/s].
    body_peak_ratio : ndarray, shape (r,)
        ``|x/y0|`` at each of them [-].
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

    The peaks are bracketed on a fine grid and polished with a bounded
    scalar maximisation of the exact ``|x/y0|``.
    """
    omega_max = check_real("omega_max", omega_max, _OMEGA_BOX)
    grid = np.geomspace(0.05, omega_max, 4000)
    body = linear_response(vehicle, grid).amplitude[:, 0]
    idx = np.flatnonzero((body[1:-1] > body[:-2]) & (body[1:-1] >= body[2:])) + 1
    peaks, ratios = [], []
    for i in idx:
        res = scipy.optimize.minimize_scalar(
            lambda w: -linear_response(vehicle, [w]).amplitude[0, 0],
            bounds=(grid[i - 1], grid[i + 1]), method="bounded", options={"xatol": 1e-10},
        )
        peaks.append(res.x)
        ratios.append(-res.fun)
    T = np.atleast_1d(np.asarray(wavelengths, dtype=float))
    body_peaks = np.array(peaks)
    speeds = vehicle_speed(body_peaks[:, None], T[None, :]) if body_peaks.size else np.zeros((0, T.size))
    return Resonances(natural=natural_frequencies(vehicle), body_peaks=body_peaks,
                      body_peak_ratio=np.array(ratios), wavelengths=T, speeds=speeds)


@dataclass(frozen=True)
class SpeedBands:
    """Frequency bands where a response ratio exceeds a threshold, and their speeds.

    Attributes
    ----------
    threshold : float
        the response ratio that must not be exceeded [-].
    omega : ndarray, shape (k, 2)
        [start, end] of each band [rad/s]; crossings interpolated linearly.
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


def exceedance_bands(omega: NDArray[np.float64], values: NDArray[np.float64], threshold: float) -> NDArray:
    """``[start, end]`` of every run of ``values > threshold`` on the grid ``omega``, shape (k, 2).

    Band edges are interpolated linearly between grid points; a band touching
    an end of the grid ends there.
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
        a response ratio on that grid, e.g. ``|x| / y0`` [-].
    threshold : float
        the ratio not to exceed [-], > 0.
    wavelengths : array_like
        road wavelengths [m].
    """
    w = _as_omegas(omega)
    r = np.asarray(ratio, dtype=float)
    if r.shape != w.shape or not np.all(np.isfinite(r)):
        raise ValueError("`ratio` must be finite and have the shape of `omega`")
    if np.any(np.diff(w) <= 0):
        raise ValueError("`omega` must be strictly increasing")
    threshold = check_real("threshold", threshold, (0.0, False, 1e6, True, "-"))
    band_arr = exceedance_bands(w, r, threshold)
    T = np.atleast_1d(np.asarray(wavelengths, dtype=float))
    speeds = 3.6 * T[:, None, None] * band_arr[None] / (2.0 * math.pi)
    return SpeedBands(threshold=threshold, omega=band_arr, wavelengths=T, speeds=speeds)
