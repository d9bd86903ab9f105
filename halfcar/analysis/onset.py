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

The transient from rest overshoots the steady state, so ``y0_rest <= y0*``
wherever the run is long enough to reach the steady state: a wheel leaves
the road from rest at a smaller amplitude -- and, for a fixed amplitude, at a
lower frequency (the paper's separation point S) -- than once the motion has
settled (the steady onset).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..params import VehicleParams, check_real
from ..solver import DEFAULT_OPTIONS, SolverOptions, steady_peaks
from .linear import as_omegas, linear_response

__all__ = ["OnsetResult", "RestOnset", "liftoff_onset", "rest_onset"]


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
        the amplitude at which the left / right wheel first lifts [m].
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
