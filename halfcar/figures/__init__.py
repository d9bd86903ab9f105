"""Plotly figures of the half-car results (the only package that imports plotly).

Every builder takes result objects from :mod:`halfcar.solver` /
:mod:`halfcar.analysis` / :mod:`halfcar.studies` and returns a ``go.Figure``;
none computes physics.  What they do compute is presentation: ratios to the
road amplitude for display, unit conversions (deg -> rad), and decimation of
dense traces for the browser (min/max per bucket, so peaks survive).  Exports
keep the full resolution; they never go through these figures.

One module per view: :mod:`.time` (Figs. 2-4), :mod:`.phase` (Figs. 5-6),
:mod:`.steady` (the steady-state frequency response), :mod:`.window` (the paper's
window measurement, Figs. 7, 9-12), :mod:`.bifurcation`
(stroboscopic samples against omega), :mod:`.speed` (Fig. 8), :mod:`.liftoff`
(the lift-off map), :mod:`.periodicity` (the (omega, y0) periodicity map), :mod:`.ride` (tyre
forces, travel, weighted spectra), :mod:`.studies` (Figs. 13-15, design studies).  They share
:mod:`.theme` (sizes, colours, template, the final assembly), :mod:`.frequency` (the
four-panel frame of the frequency responses), :mod:`.grid`
(subplot grids), :mod:`.traces` (lines, shaded intervals, reference lines)
and :mod:`.decimate`.  The builders are re-exported here:
``figures.time_response_figure(resp)``.
"""

from __future__ import annotations

from .bifurcation import BIF_OMEGA_SHAPES, bifurcation_figure, bifurcation_placeholder_figure
from .decimate import MAX_POINTS, MAX_POINTS_3D, decimate_indices
from .frequency import FREQ_OMEGA_SHAPES
from .liftoff import LIFTOFF_MARKER_TRACES, liftoff_map_figure
from .periodicity import PMAP_MARKER_TRACE, periodicity_figure
from .phase import phase_portrait_figure
from .ride import ride_figure
from .speed import resonance_speed_figure
from .steady import steady_response_figure
from .studies import (
    STUDY_PARAMETERS,
    amplitude_study_figure,
    peak_roll_figure,
    roll_study_figure,
    roll_time_series_figure,
)
from .theme import NORMAL, PRESENTATION, Theme, message_figure
from .time import time_response_figure
from .window import frequency_response_figure, frequency_response_panel_figure, linear_response_figure

__all__ = [
    "BIF_OMEGA_SHAPES",
    "FREQ_OMEGA_SHAPES",
    "LIFTOFF_MARKER_TRACES",
    "MAX_POINTS",
    "MAX_POINTS_3D",
    "NORMAL",
    "PMAP_MARKER_TRACE",
    "PRESENTATION",
    "STUDY_PARAMETERS",
    "Theme",
    "amplitude_study_figure",
    "bifurcation_figure",
    "bifurcation_placeholder_figure",
    "decimate_indices",
    "frequency_response_figure",
    "frequency_response_panel_figure",
    "liftoff_map_figure",
    "linear_response_figure",
    "message_figure",
    "peak_roll_figure",
    "periodicity_figure",
    "phase_portrait_figure",
    "resonance_speed_figure",
    "ride_figure",
    "roll_study_figure",
    "roll_time_series_figure",
    "steady_response_figure",
    "time_response_figure",
]
