"""The road selector: which road the ride view drives over, its controls, URL keys and validation.

Pure Python (no dash import), like :mod:`.state`, which calls into it.  Four
kinds of road (URL ``road=``):

* ``sine`` -- the harmonic road of the Road panel (``y0``, ``y02``, ``ω``, and the
  left-right phase lag ``lag`` [rad]); the ride view then shows the very run of the
  time response (same cache entry);
* ``iso`` -- an ISO 8608 random profile (:func:`halfcar.iso8608_profile`): class
  ``class`` A-H, length ``length`` [m], seed ``seed``, tracks ``tracks``, driven at
  ``speed`` [km/h]; sample spacing :data:`ISO_DX`;
* ``bump`` -- a half-cosine bump (:func:`halfcar.bump_profile`): length ``bump_len``
  [m], height ``bump_h`` [m], under ``bump_wheels``, driven at ``speed``;
* ``pothole`` -- a half-cosine pothole: ``hole_len`` [m], depth ``hole_d`` [m],
  under ``hole_wheels``, driven at ``speed``.

:func:`ride_road` turns the control values into a :class:`RideRoad` (or a
ValueError naming the control), :meth:`RideRoad.as_store` into the JSON the
``ride`` sub-store carries, and :func:`restore_road` (for a store that came
back from the browser, so possibly forged) back again with the same checks.
Only the controls of the selected kind are part of it: changing the seed while
the bump is selected recomputes nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..params import Road, check_int, check_real
from ..roads import ISO8608_CLASSES, TRACKS, RoadProfile, bump_profile, iso8608_profile, pothole_profile
from . import ids
from .controls import Control

__all__ = [
    "DRIVE_LIMIT",
    "ISO_DX",
    "KINDS",
    "LAG_STEP",
    "ROAD_DEFAULTS",
    "ROAD_HELP",
    "ROAD_NUMBERS",
    "ROAD_SLIDERS",
    "URL_KEYS",
    "RideRoad",
    "encode_road",
    "parse_road_value",
    "rattle_of",
    "restore_road",
    "ride_road",
    "snap_lag",
]

#: The kinds of road of the selector, in display order, with their labels.
KINDS: dict[str, str] = {"sine": "sine", "iso": "ISO 8608", "bump": "bump", "pothole": "pothole"}
CLASSES = tuple(ISO8608_CLASSES)
WHEELS = ("both", "left", "right")
#: Sample spacing of the ISO 8608 profiles [m] (the CLI's default).
ISO_DX = 0.05
#: Sample spacing of the bump and pothole profiles [m], and their flat road before and after [m].
EVENT_DX = 0.01
EVENT_LEAD_IN, EVENT_LEAD_OUT = 5.0, 20.0
#: Longest drive the dashboard computes [s]: a longer one is refused with a message (use the CLI).
DRIVE_LIMIT = 60.0
#: Step of the phase-lag slider [rad] (5 degrees: pi/4, pi/3, pi/2 and pi are steps).
LAG_STEP = math.pi / 36


#: The road selector's sliders (the phase lag is in the Road panel, with the sine road).
ROAD_SLIDERS: dict[str, Control] = {
    s.id: s
    for s in (
        Control(ids.LAG, "Left–right phase lag", "rad", -math.pi, math.pi, LAG_STEP, 0.0, "{:.3f}"),
        Control(ids.RIDE_SPEED, "Speed over the road v", "km/h", 5.0, 250.0, 1.0, 80.0, "{:.0f}"),
        Control(ids.BUMP_LEN, "Bump length", "m", 0.1, 5.0, 0.05, 0.5, "{:.2f}"),
        Control(ids.BUMP_H, "Bump height", "m", 0.0, 0.2, 0.005, 0.05, "{:.3f}"),
        Control(ids.HOLE_LEN, "Pothole length", "m", 0.1, 5.0, 0.05, 0.5, "{:.2f}"),
        Control(ids.HOLE_D, "Pothole depth", "m", 0.0, 0.2, 0.005, 0.05, "{:.3f}"),
    )
}
#: Number boxes: the ISO profile's length and seed, the ride view's rattle-space limit.
ROAD_NUMBERS: dict[str, Control] = {
    s.id: s
    for s in (
        Control(ids.ISO_LENGTH, "Length L", "m", 10.0, 1000.0, 10.0, 200.0),
        Control(ids.SEED, "Seed", "-", 0.0, float(2**32 - 1), 1.0, 0.0, "{:.0f}"),
        Control(ids.RATTLE, "Rattle space", "m", 0.0, 0.5, 0.005, 0.08, lo_open=True),
    )
}
ROAD_SPECS: dict[str, Control] = {**ROAD_SLIDERS, **ROAD_NUMBERS}
#: The text controls with a fixed set of values.
ROAD_CHOICES: dict[str, tuple[str, ...]] = {
    ids.ROAD: tuple(KINDS),
    ids.ISO_CLASS: CLASSES,
    ids.TRACKS: TRACKS,
    ids.BUMP_WHEELS: WHEELS,
    ids.HOLE_WHEELS: WHEELS,
}

ROAD_DEFAULTS: dict[str, Any] = {
    **{k: s.default for k, s in ROAD_SPECS.items()},
    ids.ROAD: "sine",
    ids.ISO_CLASS: "C",
    ids.TRACKS: "correlated",
    ids.BUMP_WHEELS: "both",
    ids.HOLE_WHEELS: "left",
}
ROAD_DEFAULTS[ids.SEED] = 0

ROAD_HELP: dict[str, str] = {
    ids.ROAD: "the road the ride view drives over: the sine road above (the same run as the time "
              "response), an ISO 8608 random road, a bump or a pothole; the other views use the sine road",
    ids.LAG: "lag [rad] — how far the right road lags the left one: xr2 = y02 sin(ωt − lag); 0 is the "
             "paper's in-phase road (pure bounce for equal amplitudes), π a pure roll input. Acts on the "
             "time response, the phase portraits, the car, the frequency response and the bifurcation "
             "diagram (the resonance speeds and the lift-off map are for the in-phase road)",
    ids.RIDE_SPEED: "v [km/h] — the constant speed at which the car drives over the ISO road, the bump "
                    "or the pothole",
    ids.ISO_CLASS: "ISO 8608 road class: A (very good) to H (very poor); the displacement PSD is "
                   "Gd(n) = Gd(n0)·(n/n0)^−2 at n0 = 0.1 cycles/m, Gd(n0) = 16e-6 m³ for A, 4× per class",
    ids.ISO_LENGTH: f"L [m] — length of the random profile (10 to 1000 m, samples every {ISO_DX:g} m); the "
                    "run drives all of it",
    ids.SEED: "seed — the random phases of the profile: the same seed gives the same road (0 to 2³²−1)",
    ids.TRACKS: "how the right wheel's track relates to the left one: identical (no roll input), "
                "independent, or correlated by the isotropic-road coherence (Robson 1979)",
    ids.BUMP_LEN: "length of the half-cosine bump along the road [m]",
    ids.BUMP_H: "height of the half-cosine bump [m]",
    ids.BUMP_WHEELS: "which wheels run over the bump",
    ids.HOLE_LEN: "length of the half-cosine pothole along the road [m]",
    ids.HOLE_D: "depth of the half-cosine pothole [m]",
    ids.HOLE_WHEELS: "which wheels drop into the pothole",
    ids.RATTLE: "rattle space [m] — the suspension travel (either way from static) the suspension "
                "has before it hits its bump stop; the ride view counts the time beyond it",
}


def snap_lag(value: float) -> float:
    """The phase lag on the slider's grid when within 1e-9 rad of a step (the URL keeps 10 digits).

    ``3.141592654`` (π written to 10 digits, a hair above π) comes back as π exactly, and the
    slider's float noise (``4e-16``) as 0.
    """
    v = float(value)
    k = round(v / LAG_STEP)
    snapped = k * LAG_STEP if abs(v - k * LAG_STEP) <= 1e-9 else v
    return min(max(snapped, -math.pi), math.pi) if abs(snapped) <= math.pi + 1e-9 else snapped


# --- the road of the ride view ------------------------------------------------------------------


@dataclass(frozen=True)
class RideRoad:
    """The road of the ride view, validated.

    Attributes
    ----------
    kind : str
        one of :data:`KINDS`.
    harmonic : Road or None
        the sine road (kind "sine").
    t_end : float or None
        the sine road's run [s] (the time response's).
    start : str or None
        how the sine road's run starts ("rest" or "steady").
    speed : float or None
        the driving speed of a profile road [km/h].
    road_class, length, seed, tracks : str, float, int, str or None
        the ISO 8608 profile (class, length [m], seed, tracks).
    size : float or None
        bump height or pothole depth [m]; ``length`` is then the event's length [m].
    wheels : str or None
        which wheels meet the bump or pothole.
    """

    kind: str
    harmonic: Road | None = None
    t_end: float | None = None
    start: str | None = None
    speed: float | None = None
    road_class: str | None = None
    length: float | None = None
    seed: int | None = None
    tracks: str | None = None
    size: float | None = None
    wheels: str | None = None

    def as_store(self) -> dict[str, Any]:
        """The JSON the ``ride`` sub-store carries: the kind and its own inputs only."""
        if self.kind == "sine":
            h = self.harmonic
            return {"kind": "sine", "y01": h.y01, "y02": h.y02, "omega": h.omega, "phase": h.phase,
                    "t_end": self.t_end, "start": self.start}
        if self.kind == "iso":
            return {"kind": "iso", "speed": self.speed, "class": self.road_class, "length": self.length,
                    "seed": self.seed, "tracks": self.tracks}
        size = "height" if self.kind == "bump" else "depth"
        return {"kind": self.kind, "speed": self.speed, "length": self.length, size: self.size,
                "wheels": self.wheels}

    def profile(self, track_width: float) -> RoadProfile:
        """The road profile of a profile road (not for the sine road) under wheels ``track_width`` [m] apart.

        (The track width sets how alike the two tracks of a correlated ISO 8608 road are.)
        """
        if self.kind == "iso":
            return iso8608_profile(self.road_class, self.length, ISO_DX, self.seed, self.tracks,
                                   track_width=track_width)
        if self.kind in ("bump", "pothole"):
            make = bump_profile if self.kind == "bump" else pothole_profile
            return make(self.length, self.size, EVENT_DX, self.wheels, lead_in=EVENT_LEAD_IN,
                        lead_out=EVENT_LEAD_OUT)
        raise ValueError("the sine road has no profile")

    @property
    def duration(self) -> float:
        """How long the run takes [s]."""
        if self.kind == "sine":
            return float(self.t_end)
        total = self.length if self.kind == "iso" else EVENT_LEAD_IN + self.length + EVENT_LEAD_OUT
        return total / (self.speed / 3.6)

    def describe(self) -> str:
        """The road in a few words, for titles and file names' readers."""
        if self.kind == "sine":
            h = self.harmonic
            amp = f"y0 = {h.y01:g} m" if h.y01 == h.y02 else f"y01 = {h.y01:g} m, y02 = {h.y02:g} m"
            lag = f", lag {h.phase:.3g} rad" if h.phase else ""
            return f"sine road, {amp}, ω = {h.omega:g} rad/s{lag}"
        if self.kind == "iso":
            return (f"ISO 8608 class {self.road_class}, {self.length:g} m, seed {self.seed}, "
                    f"{self.tracks} tracks, at {self.speed:g} km/h")
        what = "bump" if self.kind == "bump" else "pothole"
        size = "high" if self.kind == "bump" else "deep"
        under = "both wheels" if self.wheels == "both" else f"the {self.wheels} wheel"
        return f"{what} {self.size:g} m {size}, {self.length:g} m long, under {under}, at {self.speed:g} km/h"


def _choice(key: str, value: Any) -> str:
    choices = ROAD_CHOICES[key]
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"`{key}` must be one of {', '.join(choices)}, got {str(value)[:40]!r}")
    return value


def _number(key: str, value: Any, name: str | None = None) -> float:
    spec = ROAD_SPECS[key]
    return check_real(name or key, value, spec.limits)


def _seed(value: Any) -> int:
    if isinstance(value, float) and math.isfinite(value) and value == int(value):
        value = int(value)
    return check_int("seed", value, 0, 2**32 - 1)


def _check_duration(road: RideRoad) -> RideRoad:
    t = road.duration
    if t > DRIVE_LIMIT:
        raise ValueError(f"the drive takes {t:.4g} s, over the dashboard's limit of {DRIVE_LIMIT:g} s: "
                         f"drive faster or over a shorter road (`{ids.RIDE_SPEED}`, `{ids.ISO_LENGTH}`)")
    return road


def ride_road(values: dict[str, Any], harmonic: Road, t_end: float, start: str) -> RideRoad:
    """The road of the ride view from the control values (only the selected kind's are read).

    ``harmonic``, ``t_end`` and ``start`` are the sine road and its run, already validated.

    Raises
    ------
    ValueError
        naming the control (its URL key) that is out of range.
    """
    kind = _choice(ids.ROAD, values.get(ids.ROAD, ROAD_DEFAULTS[ids.ROAD]))
    if kind == "sine":
        return RideRoad("sine", harmonic=harmonic, t_end=t_end, start=start)
    speed = _number(ids.RIDE_SPEED, values.get(ids.RIDE_SPEED))
    if kind == "iso":
        road = RideRoad("iso", speed=speed, road_class=_choice(ids.ISO_CLASS, values.get(ids.ISO_CLASS)),
                        length=_number(ids.ISO_LENGTH, values.get(ids.ISO_LENGTH)),
                        seed=_seed(values.get(ids.SEED)), tracks=_choice(ids.TRACKS, values.get(ids.TRACKS)))
    elif kind == "bump":
        road = RideRoad("bump", speed=speed, length=_number(ids.BUMP_LEN, values.get(ids.BUMP_LEN)),
                        size=_number(ids.BUMP_H, values.get(ids.BUMP_H)),
                        wheels=_choice(ids.BUMP_WHEELS, values.get(ids.BUMP_WHEELS)))
    else:
        road = RideRoad("pothole", speed=speed, length=_number(ids.HOLE_LEN, values.get(ids.HOLE_LEN)),
                        size=_number(ids.HOLE_D, values.get(ids.HOLE_D)),
                        wheels=_choice(ids.HOLE_WHEELS, values.get(ids.HOLE_WHEELS)))
    return _check_duration(road)


#: The keys of each kind's store (besides "kind").
_STORE_KEYS = {
    "sine": ("y01", "y02", "omega", "phase", "t_end", "start"),
    "iso": ("speed", "class", "length", "seed", "tracks"),
    "bump": ("speed", "length", "height", "wheels"),
    "pothole": ("speed", "length", "depth", "wheels"),
}
_T_END_BOX = (1.0, True, 20.0, True, "s")


def restore_road(value: Any) -> RideRoad:
    """The :class:`RideRoad` of a ``ride`` sub-store's ``road`` (possibly forged); ValueError if bad."""
    if not isinstance(value, dict) or value.get("kind") not in _STORE_KEYS:
        raise ValueError(f"`road` must be an object with a `kind` among {', '.join(_STORE_KEYS)}")
    kind = value["kind"]
    keys = _STORE_KEYS[kind]
    if set(value) != {"kind", *keys}:
        raise ValueError(f"the {kind} road must have exactly the fields kind, {', '.join(keys)}")
    if kind == "sine":
        start = value["start"]
        if not isinstance(start, str) or start not in ("rest", "steady"):
            raise ValueError(f"`start` must be rest or steady, got {str(start)[:40]!r}")
        harmonic = Road(y01=value["y01"], y02=value["y02"], omega=value["omega"], phase=value["phase"])
        return RideRoad("sine", harmonic=harmonic, t_end=check_real("t_end", value["t_end"], _T_END_BOX),
                        start=start)
    speed = _number(ids.RIDE_SPEED, value["speed"], "speed")
    if kind == "iso":
        road = RideRoad("iso", speed=speed, road_class=_choice(ids.ISO_CLASS, value["class"]),
                        length=_number(ids.ISO_LENGTH, value["length"], "length"), seed=_seed(value["seed"]),
                        tracks=_choice(ids.TRACKS, value["tracks"]))
    elif kind == "bump":
        road = RideRoad("bump", speed=speed, length=_number(ids.BUMP_LEN, value["length"], "length"),
                        size=_number(ids.BUMP_H, value["height"], "height"),
                        wheels=_choice(ids.BUMP_WHEELS, value["wheels"]))
    else:
        road = RideRoad("pothole", speed=speed, length=_number(ids.HOLE_LEN, value["length"], "length"),
                        size=_number(ids.HOLE_D, value["depth"], "depth"),
                        wheels=_choice(ids.HOLE_WHEELS, value["wheels"]))
    return _check_duration(road)


def rattle_of(value: Any) -> tuple[float, str | None]:
    """The rattle-space limit [m] of the ride view's box, or the default and a note saying why."""
    spec = ROAD_NUMBERS[ids.RATTLE]
    try:
        return check_real("rattle", value, spec.limits), None
    except ValueError as exc:
        return spec.default, (f"The rattle space must be a number in (0, {spec.hi:g}] m ({str(exc)[:120]}); "
                              f"using {spec.default:g} m.")


# --- URL -------------------------------------------------------------------------------------------


def parse_road_value(key: str, raw: str, values: dict[str, Any], warnings: list[str]) -> None:
    """One URL value of the road selector into ``values``, or a warning and the default."""
    if key in ROAD_CHOICES:
        if raw in ROAD_CHOICES[key]:
            values[key] = raw
        else:
            warnings.append(f"`{key}={raw}` must be one of {', '.join(ROAD_CHOICES[key])}; "
                            f"using {ROAD_DEFAULTS[key]}")
        return
    spec = ROAD_SPECS[key]
    default = spec.fmt.format(spec.default)
    try:
        v = float(raw)
    except ValueError:
        warnings.append(f"`{key}={raw}` is not a number; using {default}")
        return
    if key == ids.LAG and math.isfinite(v):
        v = snap_lag(v)
    if key == ids.SEED:
        if not (math.isfinite(v) and v == int(v) and 0 <= v <= spec.hi):
            warnings.append(f"`{key}={raw}` must be a whole number in [0, {spec.hi:.0f}]; using {default}")
            return
        values[key] = int(v)
        return
    try:
        values[key] = check_real(key, v, spec.limits)
    except ValueError:
        lo = "(" if spec.lo_open else "["
        warnings.append(f"`{key}={raw}` is outside {lo}{spec.lo:g}, {spec.hi:g}] [{spec.unit}]; "
                        f"using {default}")


#: Every URL key of the road selector.
URL_KEYS = frozenset(ROAD_DEFAULTS)


#: The order of the road selector's keys in a URL.
_URL_ORDER = (ids.LAG, *ids.ROAD_CONTROLS, ids.RATTLE)


def encode_road(values: dict[str, Any]) -> list[tuple[str, str]]:
    """The URL pairs of the road selector's controls that differ from their defaults."""
    out = []
    for key in _URL_ORDER:
        default = ROAD_DEFAULTS[key]
        v = values.get(key)
        if v is None:
            continue
        if isinstance(default, str):
            if v != default:
                out.append((key, str(v)))
            continue
        try:
            f = float(v)
        except (TypeError, ValueError):
            continue
        if abs(f - default) > 1e-12 * max(1.0, abs(default)):
            out.append((key, f"{f:.0f}" if key == ids.SEED else f"{f:.10g}"))
    return out

