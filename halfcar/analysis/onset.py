"""Where the wheels start to leave the road.

``y0*(omega) = min_i x_Ti / |H_i(omega) - 1|``: the smallest equal road
amplitude at which a tyre deflection of the linear steady state reaches its
static compression -- the steady-state (grazing) onset.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..params import VehicleParams
from .linear import linear_response

__all__ = ["OnsetResult", "liftoff_onset"]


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
