"""Compiled hot loops of the piecewise-linear solver (numba), and nothing else.

* :mod:`.series` -- the exact flow inside one contact mode: the road as a
  linear input model (harmonic, or piecewise linear between road samples),
  the exact step ``w(t+h) = E w + G u + cE`` with the forcing block ``G``
  summed from its Taylor series (nothing divided by ``(i w I - A)``: exact
  next to an undamped resonance), Taylor partial steps, polynomials;
* :mod:`.events` -- lift-off and touch-down located inside a step;
* :mod:`.integrate` -- the time-stepping loop, with peaks and tangents;
* :mod:`.drivers` -- Newton on the stroboscopic map, parallel sweeps.
"""

from .drivers import shoot, sweep, sweep_serial
from .integrate import (
    RESYNC,
    STATUS_EVENT_BUDGET,
    STATUS_OK,
    TANGENT_MATRIX,
    TANGENT_NONE,
    TANGENT_VECTOR,
    integrate,
    run,
)
from .series import KIND_HARMONIC, KIND_RAMP, ROOT_TOL, forcing_series, input_matrix

__all__ = [
    "KIND_HARMONIC",
    "KIND_RAMP",
    "RESYNC",
    "ROOT_TOL",
    "STATUS_EVENT_BUDGET",
    "STATUS_OK",
    "TANGENT_MATRIX",
    "TANGENT_NONE",
    "TANGENT_VECTOR",
    "forcing_series",
    "input_matrix",
    "integrate",
    "run",
    "shoot",
    "sweep",
    "sweep_serial",
]
