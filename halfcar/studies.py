"""Design studies of the paper (Figs. 12-15): sweeps over one parameter.

* :func:`mass_centre_study` -- roll over the mass-centre ratio ``p = b1/b``
  (Figs. 14-15), with the paper's "16 %" comparison of the peak roll with
  and without separation;
* :func:`anti_roll_study` -- roll for several anti-roll stiffnesses ``kR``
  (Figs. 12-13), with the danger zones where roll exceeds a threshold;
* :func:`amplitude_study` -- the separation response for several road
  amplitudes ("different road surfaces"), each with its separation point.

Each study is a loop of exact sweeps; ``progress(done, total)`` is called
after every sweep so that a caller can show a bar or cancel.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .analysis import SweepResult, exceedance_bands, frequency_grid, sweep
from .params import Road, VehicleParams, check_real
from .solver import DEFAULT_OPTIONS, SolverOptions, TimeResponse, simulate

__all__ = [
    "ROLL_INDEX",
    "ParameterStudy",
    "amplitude_study",
    "anti_roll_study",
    "mass_centre_study",
    "roll_time_series",
]

#: The paper's mass-centre range (Fig. 15): p = 0.30 to 0.50 in steps of 0.01.
P_VALUES = tuple(np.round(np.linspace(0.3, 0.5, 21), 10))
#: Column of the roll angle in ``SweepResult.linear`` / ``.separation``.
ROLL_INDEX = 1
Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class ParameterStudy:
    """Frequency sweeps over the values of one design parameter.

    Attributes
    ----------
    parameter : str
        ``"p"`` [-], ``"kR"`` [N m/rad] or ``"y0"`` [m].
    values : ndarray, shape (k,)
        the parameter values, in the order of ``sweeps``.
    sweeps : tuple of SweepResult, length k
        one sweep per value, all on the same frequency grid.
    compute_seconds : float
        wall time of the whole study [s].
    """

    parameter: str
    values: NDArray[np.float64]
    sweeps: tuple[SweepResult, ...]
    compute_seconds: float

    @property
    def omega(self) -> NDArray[np.float64]:
        """The common frequency grid [rad/s]."""
        return self.sweeps[0].omega

    def curves(self, coordinate: int = ROLL_INDEX, separation: bool = True) -> NDArray[np.float64]:
        """Amplitude of ``coordinate`` (0 x, 1 phi, 2 x1, 3 x2) per value and frequency, shape (k, n)."""
        return np.array([(s.separation if separation else s.linear)[:, coordinate] for s in self.sweeps])

    def peaks(self, coordinate: int = ROLL_INDEX, separation: bool = True) -> NDArray[np.float64]:
        """Maximum over the frequency grid of each curve, shape (k,) [m or rad]."""
        return self.curves(coordinate, separation).max(axis=1)

    def relative_difference(self, coordinate: int = ROLL_INDEX) -> NDArray[np.float64]:
        """``(peak with separation - peak linear) / peak with separation``, shape (k,) [-].

        The share of the true (separating) peak that the linear model misses.
        Zero where the peak vanishes (below 1e-9 m or rad: roll at p = 0.5 on
        an equal road is rounding noise, not a response).
        """
        sep = self.peaks(coordinate, True)
        lin = self.peaks(coordinate, False)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(sep > 1e-9, (sep - lin) / sep, 0.0)

    def separation_points(self) -> list[float | None]:
        """The separation point S of each sweep [rad/s] (None: no lift-off on the grid)."""
        return [s.separation_omega for s in self.sweeps]

    def danger_zones(self, threshold: float, coordinate: int = ROLL_INDEX,
                     separation: bool = True) -> list[NDArray[np.float64]]:
        """Per value, the ``[start, end]`` frequency bands where the amplitude exceeds ``threshold``."""
        threshold = check_real("threshold", threshold, (0.0, False, 1e6, True, "m or rad"))
        return [exceedance_bands(self.omega, curve, threshold)
                for curve in self.curves(coordinate, separation)]


def _run(parameter: str, values: Sequence[float], vehicles: Sequence[VehicleParams],
         amplitudes: Sequence[tuple[float, float]], omega: ArrayLike | None, t_min: float,
         periods: float, options: SolverOptions, progress: Progress | None) -> ParameterStudy:
    grid = frequency_grid() if omega is None else np.asarray(omega, dtype=float)
    start = time.perf_counter()
    sweeps = []
    for i, (vehicle, (y01, y02)) in enumerate(zip(vehicles, amplitudes, strict=True)):
        sweeps.append(sweep(vehicle, y01, y02, grid, t_min=t_min, periods=periods, options=options))
        if progress is not None:
            progress(i + 1, len(vehicles))
    return ParameterStudy(parameter=parameter, values=np.asarray(values, dtype=float),
                          sweeps=tuple(sweeps), compute_seconds=time.perf_counter() - start)


def _values(name: str, values: ArrayLike, box: tuple[float, bool, float, bool, str]) -> list[float]:
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    if arr.ndim != 1 or not 1 <= arr.size <= 200:
        raise ValueError(f"`{name}` must be 1 to 200 values")
    return [check_real(name, float(v), box) for v in arr]


def mass_centre_study(
    vehicle: VehicleParams,
    p_values: ArrayLike = P_VALUES,
    y0: float = 0.1,
    omega: ArrayLike | None = None,
    *,
    t_min: float = 6.0,
    periods: float = 20.0,
    options: SolverOptions = DEFAULT_OPTIONS,
    progress: Progress | None = None,
) -> ParameterStudy:
    """Roll response over the mass-centre ratio ``p = b1/b`` (Figs. 14-15).

    Parameters
    ----------
    vehicle : VehicleParams
        the car; its track ``b`` is kept and the mass centre moved.
    p_values : array_like
        mass-centre ratios [-], each in (0, 1); default 0.30 to 0.50 in steps of 0.01.
    y0 : float
        equal road amplitude [m].
    omega : array_like, optional
        frequency grid [rad/s]; default 1-100 rad/s, 400 points.
    progress : callable, optional
        ``progress(done, total)`` after each sweep.
    """
    ps = _values("p", p_values, (0.0, False, 1.0, False, "-"))
    y0 = check_real("y0", y0)
    return _run("p", ps, [vehicle.with_ratio(p) for p in ps], [(y0, y0)] * len(ps),
                omega, t_min, periods, options, progress)


def anti_roll_study(
    vehicle: VehicleParams,
    kR_values: ArrayLike = (25000.0, 1000.0),
    y0: float = 0.1,
    omega: ArrayLike | None = None,
    *,
    t_min: float = 6.0,
    periods: float = 20.0,
    options: SolverOptions = DEFAULT_OPTIONS,
    progress: Progress | None = None,
) -> ParameterStudy:
    """Roll response for several anti-roll stiffnesses ``kR`` [N m/rad] (Figs. 12-13)."""
    kRs = _values("kR", kR_values, (0.0, True, 1e8, True, "N m/rad"))
    y0 = check_real("y0", y0)
    return _run("kR", kRs, [replace(vehicle, kR=k) for k in kRs], [(y0, y0)] * len(kRs),
                omega, t_min, periods, options, progress)


def amplitude_study(
    vehicle: VehicleParams,
    y0_values: ArrayLike = (0.02, 0.05, 0.1),
    omega: ArrayLike | None = None,
    *,
    t_min: float = 6.0,
    periods: float = 20.0,
    options: SolverOptions = DEFAULT_OPTIONS,
    progress: Progress | None = None,
) -> ParameterStudy:
    """Separation frequency response for several equal road amplitudes ``y0`` [m]."""
    y0s = _values("y0", y0_values, (0.0, True, 1.0, True, "m"))
    return _run("y0", y0s, [vehicle] * len(y0s), [(y, y) for y in y0s],
                omega, t_min, periods, options, progress)


def roll_time_series(
    vehicle: VehicleParams,
    p_values: ArrayLike,
    road: Road,
    t_end: float = 5.0,
    samples: int = 2001,
) -> tuple[TimeResponse, ...]:
    """Time responses for several mass-centre ratios on one road (Fig. 14)."""
    ps = _values("p", p_values, (0.0, False, 1.0, False, "-"))
    return tuple(simulate(vehicle.with_ratio(p), road, t_end, samples) for p in ps)
