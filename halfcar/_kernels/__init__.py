"""Compiled hot loops of the piecewise-linear solver (numba), and nothing else.

* :mod:`.series` -- the exact flow inside one contact mode: the road as a
  linear input model (harmonic, or piecewise linear between road samples),
  the exact step ``w(t+h) = E w + G u + cE`` with the forcing block ``G``
  summed from its Taylor series (nothing divided by ``(i w I - A)``: exact
  next to an undamped resonance), Taylor partial steps and coefficients;
* :mod:`.roots` -- polynomials on a step: evaluation, bracketed roots, Hermite bounds;
* :mod:`.events` -- lift-off and touch-down located inside a step;
* :mod:`.integrate` -- the time-stepping loop, with peaks and tangents;
* :mod:`.drivers` -- Newton on the stroboscopic map, sweeps over frequency.

Compiled code is cached on disk; :mod:`._compile` makes an edit to any of
these modules recompile all of them (numba alone would keep a stale copy of
a function compiled into another module's) and compiles them with LLVM's
SLP vectoriser.
"""

from . import _compile

_compile.install_cache_locators()
_compile.lock_cache_index()

from . import drivers as _drivers  # noqa: E402
from . import events as _events  # noqa: E402
from . import integrate as _integrate  # noqa: E402
from . import roots as _roots  # noqa: E402
from . import series as _series  # noqa: E402
from .drivers import shoot, sweep  # noqa: E402
from .integrate import (  # noqa: E402
    RESYNC,
    STATUS_EVENT_BUDGET,
    STATUS_OK,
    TANGENT_MATRIX,
    TANGENT_NONE,
    TANGENT_VECTOR,
    integrate,
    run,
)
from .roots import ROOT_TOL  # noqa: E402
from .series import KIND_HARMONIC, KIND_RAMP, forcing_series, input_matrix, prepare  # noqa: E402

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
    "prepare",
    "run",
    "shoot",
    "sweep",
]

_compile.vectorise(_series, _roots, _events, _integrate, _drivers)
