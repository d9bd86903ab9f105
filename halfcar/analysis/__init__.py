"""Frequency-domain analysis of the half-car, one concept per module.

* :mod:`.linear` -- the exact linear steady state (all wheels down);
* :mod:`.sweep` -- the paper's window measurement of the response with separation;
* :mod:`.onset` -- where the wheels start to leave the road;
* :mod:`.speeds` -- eq. 13, resonance speeds and the speed bands to avoid;
* :mod:`.orbits` -- periodic orbits by shooting, with their Floquet multipliers;
* :mod:`.steady` -- the steady-state frequency response: branches, stability, bifurcations;
* :mod:`.bifurcation` -- Poincare samples against omega, periods, Lyapunov exponents.
"""

from .bifurcation import BifurcationDiagram, PeriodicityMap, bifurcation_diagram, periodicity_map
from .continuation import Bifurcation
from .linear import MAX_POINTS, LinearResponse, frequency_grid, linear_response
from .onset import OnsetResult, RestOnset, liftoff_onset, rest_onset, separation_point
from .orbits import PeriodicOrbit, periodic_orbit
from .speeds import (
    WAVELENGTHS,
    Resonances,
    SpeedBands,
    body_speed_bands,
    exceedance_bands,
    resonances,
    speed_bands,
    vehicle_speed,
)
from .steady import Branch, SteadySweep, steady_sweep
from .sweep import SweepResult, sweep

__all__ = [
    "MAX_POINTS",
    "WAVELENGTHS",
    "Bifurcation",
    "BifurcationDiagram",
    "Branch",
    "LinearResponse",
    "OnsetResult",
    "PeriodicOrbit",
    "PeriodicityMap",
    "Resonances",
    "RestOnset",
    "SpeedBands",
    "SteadySweep",
    "SweepResult",
    "bifurcation_diagram",
    "body_speed_bands",
    "exceedance_bands",
    "frequency_grid",
    "liftoff_onset",
    "linear_response",
    "periodic_orbit",
    "periodicity_map",
    "resonances",
    "rest_onset",
    "separation_point",
    "speed_bands",
    "steady_sweep",
    "sweep",
    "vehicle_speed",
]
