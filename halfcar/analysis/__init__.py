"""Frequency-domain analysis of the half-car, one concept per module.

* :mod:`.linear` -- the exact linear steady state (all wheels down);
* :mod:`.sweep` -- the paper's window measurement of the response with separation;
* :mod:`.onset` -- where the wheels start to leave the road;
* :mod:`.speeds` -- eq. 13, resonance speeds and the speed bands to avoid;
* :mod:`.orbits` -- periodic orbits by shooting, with their Floquet multipliers;
* :mod:`.steady` -- the steady-state frequency response: branches, stability, bifurcations;
* :mod:`.bifurcation` -- Poincare samples against omega, periods, Lyapunov exponents.
"""

from .linear import MAX_POINTS, LinearResponse, frequency_grid, linear_response
from .onset import OnsetResult, liftoff_onset
from .speeds import (
    WAVELENGTHS,
    Resonances,
    SpeedBands,
    exceedance_bands,
    resonances,
    speed_bands,
    vehicle_speed,
)
from .sweep import SweepResult, sweep

__all__ = [
    "MAX_POINTS",
    "WAVELENGTHS",
    "LinearResponse",
    "OnsetResult",
    "Resonances",
    "SpeedBands",
    "SweepResult",
    "exceedance_bands",
    "frequency_grid",
    "liftoff_onset",
    "linear_response",
    "resonances",
    "speed_bands",
    "sweep",
    "vehicle_speed",
]
