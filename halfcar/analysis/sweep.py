"""The frequency response with wheel-road separation, as the paper measures it.

Per frequency a time response from rest over ``t_end = max(t_min, periods 2 pi/omega)``
and the peak ``|q|`` over its second half, next to the linear one (Figs. 9-12).
In the lift-off range this window measurement still holds transient and, where
the steady state is not periodic, depends on the window; the steady-state
response is :func:`halfcar.analysis.steady.steady_sweep`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..params import VehicleParams, check_real
from ..solver import DEFAULT_OPTIONS, MAX_T_END, SolverOptions, check_inputs, steady_peaks
from .linear import as_omegas, frequency_grid, linear_response
from .steady import SteadySweep, steady_sweep

__all__ = ["SweepResult", "sweep"]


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
    t_min: float | None = None,
    periods: float | None = None,
    initial: str | None = None,
    response: str = "window",
    phase: float = 0.0,
    options: SolverOptions = DEFAULT_OPTIONS,
) -> SweepResult | SteadySweep:
    """Frequency response with wheel-road separation (Figs. 9-12 of the paper).

    ``response="window"`` (default) is the paper's measurement.  For each
    ``omega`` the half-car starts at rest in static equilibrium (or on its
    linear steady orbit, ``initial="steady"``) and is simulated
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
        road frequencies [rad/s], taken in increasing order (the result's ``omega`` is sorted);
        default :func:`frequency_grid` (1-100 rad/s, 400 points).
    t_min : float, optional
        shortest simulated duration [s]; default 6.
    periods : float, optional
        number of road periods simulated at least; default 20.
    initial : {"rest", "steady"}, optional
        the start of each run; default "rest".
    response : {"window", "steady"}
        ``"window"``: the paper's peak over the second half of a short run
        (transient residue and, where the motion is not periodic, a number
        that depends on the window); ``"steady"``: the steady state, orbit by
        orbit, with its period and stability (:func:`.steady.steady_sweep`;
        ``t_min``, ``periods`` and ``initial`` do not apply and are refused).
    phase : float
        lag of the right road behind the left [rad] (0: the paper's in-phase road).
    options : SolverOptions

    Returns
    -------
    SweepResult, or SteadySweep for ``response="steady"``
    """
    if response not in ("window", "steady"):
        raise ValueError(f"`response` must be 'window' or 'steady', got {response!r}")
    window = {"t_min": t_min, "periods": periods, "initial": initial}
    if response == "steady":
        given = [f"`{name}`" for name, value in window.items() if value is not None]
        if given:
            raise ValueError(f"{', '.join(given)}: settings of the window measurement, not used by "
                             "`response` steady (orbits, not a run from a start)")
        return steady_sweep(vehicle, y01, y02, omega, phase=phase, options=options)
    initial = "rest" if initial is None else initial
    if initial not in ("rest", "steady"):
        raise ValueError(f"`initial` must be 'rest' or 'steady', got {initial!r}")
    check_inputs(vehicle, options)
    phase = check_real("phase", phase)
    y01 = check_real("y01", y01)
    y02 = y01 if y02 is None else check_real("y02", y02)
    t_min = check_real("t_min", 6.0 if t_min is None else t_min, (0.0, False, MAX_T_END, True, "s"))
    periods = check_real("periods", 20.0 if periods is None else periods, (0.0, False, 1e6, True, "-"))
    omegas = frequency_grid() if omega is None else np.sort(as_omegas(omega))
    start = time.perf_counter()
    t_end = np.maximum(t_min, periods * 2.0 * np.pi / omegas)
    if t_end.max() > MAX_T_END:
        raise ValueError(
            f"`periods` = {periods:g} gives t_end = {t_end.max():.3g} s at omega = {omegas.min():g} rad/s, "
            f"over the limit of {MAX_T_END:g} s"
        )
    peaks = steady_peaks(vehicle, y01, y02, omegas, t_end, initial=initial, phase=phase, options=options)
    lin = linear_response(vehicle, omegas, y01, y02, phase)
    elapsed = time.perf_counter() - start
    return SweepResult(
        omega=omegas, linear=lin.amplitude, separation=peaks.peaks, airborne=peaks.airborne,
        n_events=peaks.n_events, n_steps=peaks.n_steps, t_end=t_end, y01=y01, y02=y02,
        t_min=t_min, periods=periods, initial=initial, compute_seconds=elapsed,
    )
