"""The dashboard's presets: named control values over the Table 1 defaults.

The paper's figures (Figs. 2-13) and the places where Table 1's steady state
bifurcates at y0 = 0.1 m.  A preset sets every parameter (the defaults plus
its own values) and names the view it brings into sight; controls that are
not parameters (presentation mode) are kept.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from . import ids
from .state import DEFAULTS

__all__ = ["PRESETS", "Preset", "preset_controls", "preset_view"]


@dataclass(frozen=True)
class Preset:
    """A named set of control values over the Table 1 defaults."""

    name: str
    label: str
    description: str
    values: dict[str, Any]


PRESETS: dict[str, Preset] = {
    p.name: p
    for p in (
        Preset("table1", "Table 1", "Table 1 of the paper, y0 = 0.01 m, ω = 8 rad/s (Figs. 2, 7, 8)", {}),
        Preset(
            "fig2",
            "Fig. 2",
            "equal road, y0 = 0.01 m, ω = 8 rad/s: wheels stay on the road",
            {ids.Y0: 0.01, ids.OMEGA: 8.0},
        ),
        Preset(
            "fig3",
            "Fig. 3",
            "unequal road, y01 = 0.01 m, y02 = 0.02 m, ω = 8 rad/s",
            {ids.Y0: 0.01, ids.OMEGA: 8.0, ids.UNEQUAL: True, ids.Y02: 0.02},
        ),
        Preset(
            "fig4",
            "Fig. 4",
            "y0 = 0.1 m, ω = 20 rad/s: both wheels leave the road",
            {ids.Y0: 0.1, ids.OMEGA: 20.0},
        ),
        Preset(
            "fig5",
            "Fig. 5",
            "phase portraits of the wheels, y0 = 0.1 m, ω = 30 rad/s",
            {ids.Y0: 0.1, ids.OMEGA: 30.0, ids.PHASE_PAIR: "wheels", ids.VIEW: "phase"},
        ),
        Preset(
            "fig6",
            "Fig. 6",
            "phase portraits of body and roll, y0 = 0.1 m, ω = 30 rad/s",
            {ids.Y0: 0.1, ids.OMEGA: 30.0, ids.PHASE_PAIR: "body", ids.VIEW: "phase"},
        ),
        Preset(
            "fig9",
            "Figs. 9\u201312",
            "frequency response with separation, y0 = 0.1 m",
            {ids.Y0: 0.1, ids.OMEGA: 20.0, ids.VIEW: "freq"},
        ),
        Preset(
            "fig13",
            "Fig. 13",
            "low anti-roll stiffness kR = 1000 N m/rad, y0 = 0.1 m",
            {ids.Y0: 0.1, ids.KR: 1000.0, ids.OMEGA: 25.0, ids.VIEW: "freq"},
        ),
        # The steady states of Table 1 at y0 = 0.1 m (halfcar.steady_sweep): each run starts on the attractor.
        Preset(
            "fold",
            "Fold ω≈25.76",
            "hysteresis: between the folds at 25.742 and 25.775 rad/s two stable period-1 orbits coexist; "
            "a slow upward sweep jumps to the upper one at 25.775 (y0 = 0.1 m, steady start)",
            {ids.Y0: 0.1, ids.OMEGA: 25.76, ids.START: "steady", ids.VIEW: "freq"},
        ),
        Preset(
            "doubling",
            "Period 2 ω≈41.5",
            "just past the first period doubling (41.425 rad/s): the orbit repeats every second road period "
            "(y0 = 0.1 m, steady start)",
            {ids.Y0: 0.1, ids.OMEGA: 41.5, ids.START: "steady", ids.VIEW: "bifurcation"},
        ),
        Preset(
            "period4",
            "Period 4 ω≈62.3",
            "inside the cascade (61.70 -> period 4, 62.58 -> period 8): four loops in the phase portrait "
            "(y0 = 0.1 m, steady start)",
            {ids.Y0: 0.1, ids.OMEGA: 62.3, ids.START: "steady", ids.VIEW: "phase"},
        ),
        Preset(
            "chaos",
            "Chaos ω≈70",
            "no periodic attractor, positive Lyapunov exponent (chaotic band 64-75 rad/s; y0 = 0.1 m, "
            "started on the settled motion)",
            {ids.Y0: 0.1, ids.OMEGA: 70.0, ids.START: "steady", ids.VIEW: "bifurcation"},
        ),
        Preset(
            "reverse",
            "Period 2 ω≈88",
            "the reverse cascade out of chaos: period 16, 8, 4, 2 (from 75.93, 79.61, 83.44 rad/s) back "
            "to period 1 at 93.03 rad/s "
            "(y0 = 0.1 m, steady start)",
            {ids.Y0: 0.1, ids.OMEGA: 88.0, ids.START: "steady", ids.VIEW: "freq"},
        ),
    )
}


def preset_view(name: str) -> str:
    """The view preset ``name`` brings into sight (the one presentation mode shows)."""
    return PRESETS[name].values.get(ids.VIEW, DEFAULTS[ids.VIEW])


def preset_controls(name: str, keep: dict[str, Any] | None = None) -> dict[str, Any]:
    """All control values of preset ``name`` (Table 1 defaults plus its overrides).

    ``keep`` are the controls that are not parameters and stay as they are (presentation mode: a
    preset in presentation mode stays in it).
    """
    values = dict(DEFAULTS)
    values.update(keep or {})
    values.update(PRESETS[name].values)
    if not values[ids.UNEQUAL]:
        values[ids.Y02] = values[ids.Y0]
    return values
