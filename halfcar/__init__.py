"""halfcar: exact lift-off dynamics of the roll-plane half-car.

The 4-DOF half-car of Quy et al. (2025) -- body bounce ``x``, roll ``phi``,
wheel hop ``x1, x2`` -- on a harmonic road, with tyres that leave the road
when they extend past their static compression.  Inside each contact mode
the motion is propagated exactly (matrix exponentials) and every lift-off
and touch-down is located to 1e-12 s.

>>> import halfcar
>>> resp = halfcar.simulate(halfcar.TABLE1, halfcar.Road.equal(0.1, 20.0), t_end=5.0)
>>> resp.lift_offs(1) > 0
True
"""

from .analysis import (
    WAVELENGTHS,
    Bifurcation,
    BifurcationDiagram,
    LinearResponse,
    OnsetResult,
    PeriodicityMap,
    PeriodicOrbit,
    Resonances,
    RestOnset,
    SpeedBands,
    SteadySweep,
    SweepResult,
    bifurcation_diagram,
    body_speed_bands,
    frequency_grid,
    liftoff_onset,
    linear_response,
    periodic_orbit,
    periodicity_map,
    resonances,
    rest_onset,
    speed_bands,
    steady_sweep,
    sweep,
    vehicle_speed,
)
from .analysis.ride import RideMetrics, ride_metrics
from .drive import drive
from .model import COORDINATES, MODES, matrices, mode_systems, natural_frequencies
from .params import TABLE1, TRACK_WIDTH, Road, VehicleParams
from .roads import RoadProfile, bump_profile, iso8608_profile, pothole_profile, profile_from_csv
from .solver import BudgetError, DrivenProfile, Event, SolverOptions, TimeResponse, simulate

__version__ = "0.1.0"

__all__ = [
    "COORDINATES",
    "MODES",
    "TABLE1",
    "TRACK_WIDTH",
    "WAVELENGTHS",
    "Bifurcation",
    "BifurcationDiagram",
    "BudgetError",
    "DrivenProfile",
    "Event",
    "LinearResponse",
    "OnsetResult",
    "PeriodicOrbit",
    "PeriodicityMap",
    "Resonances",
    "RestOnset",
    "RideMetrics",
    "Road",
    "RoadProfile",
    "SolverOptions",
    "SpeedBands",
    "SteadySweep",
    "SweepResult",
    "TimeResponse",
    "VehicleParams",
    "__version__",
    "bifurcation_diagram",
    "body_speed_bands",
    "bump_profile",
    "drive",
    "frequency_grid",
    "iso8608_profile",
    "liftoff_onset",
    "linear_response",
    "matrices",
    "mode_systems",
    "natural_frequencies",
    "periodic_orbit",
    "periodicity_map",
    "pothole_profile",
    "profile_from_csv",
    "resonances",
    "rest_onset",
    "ride_metrics",
    "simulate",
    "speed_bands",
    "steady_sweep",
    "sweep",
    "vehicle_speed",
]
