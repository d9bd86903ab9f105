"""A/B comparison of two designs: the numbers an engineer compares, side by side, with their change.

:func:`design_metrics` takes one design's results -- its time response, and
optionally its window sweep (the separation point S) and its steady sweep
(the steady onset) -- and returns one :class:`Metric` per row of
:data:`METRIC_ROWS`, each with its unit and a one-line definition;
:func:`compare` pairs a baseline's metrics with the current ones and gives
the change, absolute (current - baseline) and relative [%].  A metric that
does not exist for a design (no lift-off on the swept range, a run the ride
metrics cannot take) is None, and so is every change involving it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..solver import TimeResponse
from .ride import METRICS, ride_metrics
from .steady import SteadySweep
from .sweep import SweepResult

__all__ = ["METRIC_ROWS", "Metric", "MetricChange", "compare", "design_metrics"]

#: Every row: key, label, unit, one-line definition.  Roll is in rad (the dashboard shows degrees).
METRIC_ROWS: tuple[tuple[str, str, str, str], ...] = (
    ("peak_x", "peak body bounce |x|", "m", "largest |x| of the body's mass centre over the time response"),
    ("peak_phi", "peak roll |φ|", "rad", "largest |φ| of the body over the time response"),
    ("peak_x1", "peak left wheel |x1|", "m", "largest |x1| of the left wheel over the time response"),
    ("peak_x2", "peak right wheel |x2|", "m", "largest |x2| of the right wheel over the time response"),
    ("separation_omega", "separation point S", "rad/s",
     "first lift-off from rest: the lowest ω (1–100 rad/s) at which a run from rest lifts a wheel, "
     "at this y0"),
    ("steady_onset", "steady onset", "rad/s",
     "the lowest ω at which the settled (steady) motion lifts a wheel (its orbit grazes the road)"),
    ("airborne_left", "airborne fraction, left", "-", "fraction of the time response the left wheel is "
                                                      "in the air"),
    ("airborne_right", "airborne fraction, right", "-", "fraction of the time response the right wheel is "
                                                        "in the air"),
    ("weighted_rms_body_acc", "weighted RMS body acceleration", METRICS["weighted_rms_body_acc"][0],
     "RMS of the body's vertical acceleration, ISO 2631-1 Wk weighted (what a seated person feels)"),
    ("weighted_rms_roll_acc", "weighted RMS roll acceleration", METRICS["weighted_rms_roll_acc"][0],
     "RMS of the body's roll acceleration, ISO 2631-1 We (rotational) weighted"),
    ("dlc_left", "DLC, left", "-", "dynamic load coefficient: std of the left tyre force over its static "
                                   "load"),
    ("dlc_right", "DLC, right", "-", "dynamic load coefficient: std of the right tyre force over its static "
                                     "load"),
    ("min_tyre_force_left", "min tyre force, left", "N", "smallest left tyre force; 0 when the wheel leaves "
                                                         "the road"),
    ("min_tyre_force_right", "min tyre force, right", "N", "smallest right tyre force; 0 when the wheel "
                                                           "leaves the road"),
    ("max_travel_left", "max suspension travel, left", "m", "largest left suspension deflection from static"),
    ("max_travel_right", "max suspension travel, right", "m", "largest right suspension deflection from "
                                                              "static"),
    ("rms_travel_left", "RMS suspension travel, left", "m", "RMS left suspension deflection from static"),
    ("rms_travel_right", "RMS suspension travel, right", "m", "RMS right suspension deflection from static"),
)


@dataclass(frozen=True)
class Metric:
    """One number of one design.

    Parameters
    ----------
    key, label, unit, definition : str
        as in :data:`METRIC_ROWS`.
    value : float or None
        in ``unit``; None where it does not exist (no lift-off on the range, not computed).
    """

    key: str
    label: str
    unit: str
    definition: str
    value: float | None


@dataclass(frozen=True)
class MetricChange:
    """One row of the comparison: a metric of the baseline and of the current design, and the change.

    Parameters
    ----------
    key, label, unit, definition : str
    base, current : float or None
        the baseline's and the current design's value [unit].
    delta : float or None
        ``current - base`` [unit].
    percent : float or None
        ``100 * delta / |base|`` [%]; None when ``base`` is 0 or missing.
    """

    key: str
    label: str
    unit: str
    definition: str
    base: float | None
    current: float | None
    delta: float | None
    percent: float | None


def design_metrics(resp: TimeResponse, window: SweepResult | None = None,
                   steady: SteadySweep | None = None) -> tuple[Metric, ...]:
    """The metrics of one design (:data:`METRIC_ROWS`, in that order).

    Parameters
    ----------
    resp : TimeResponse
        its time response (equally sampled, for the ride metrics).
    window : SweepResult, optional
        its window sweep on the same road amplitudes: the separation point S.
    steady : SteadySweep, optional
        its steady sweep on the same road amplitudes: the steady onset.
    """
    peaks = np.max(np.abs(resp.q), axis=0)
    values: dict[str, float | None] = {
        "peak_x": float(peaks[0]), "peak_phi": float(peaks[1]),
        "peak_x1": float(peaks[2]), "peak_x2": float(peaks[3]),
        "separation_omega": window.separation_omega if window is not None else None,
        "steady_onset": steady.steady_onset if steady is not None else None,
        "airborne_left": resp.airborne_fraction(1), "airborne_right": resp.airborne_fraction(2),
    }
    try:
        ride = ride_metrics(resp)
    except ValueError:  # not equally sampled: no ride metrics
        ride = None
    if ride is not None:
        values["weighted_rms_body_acc"] = ride.weighted_rms_body_acc
        values["weighted_rms_roll_acc"] = ride.weighted_rms_roll_acc
        for name in ("dlc", "min_tyre_force", "max_travel", "rms_travel"):
            pair = getattr(ride, name)
            values[f"{name}_left"], values[f"{name}_right"] = float(pair[0]), float(pair[1])
    return tuple(Metric(key, label, unit, text, _finite(values.get(key)))
                 for key, label, unit, text in METRIC_ROWS)


def _finite(v: float | None) -> float | None:
    return None if v is None or not np.isfinite(v) else float(v)


def compare(base: Sequence[Metric], current: Sequence[Metric]) -> tuple[MetricChange, ...]:
    """The rows of the comparison: each metric of ``current`` beside the same one of ``base``.

    Raises ValueError when the two are not the same metrics in the same order.
    """
    if [m.key for m in base] != [m.key for m in current]:
        raise ValueError("`base` and `current` must hold the same metrics")
    rows = []
    for b, c in zip(base, current, strict=True):
        delta = c.value - b.value if b.value is not None and c.value is not None else None
        percent = 100.0 * delta / abs(b.value) if delta is not None and b.value != 0 else None
        rows.append(MetricChange(c.key, c.label, c.unit, c.definition, b.value, c.value, delta, percent))
    return tuple(rows)
