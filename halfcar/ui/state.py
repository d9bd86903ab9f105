"""Dashboard state: control specifications, URL query parsing, params assembly (presets: :mod:`.presets`).

Pure Python (no dash import), so every rule here is testable without a server.
The *controls* are a flat dict ``{control id: value}``; :func:`assemble` turns
them into the params store (a JSON-able dict built with ``dataclasses.asdict``)
or an error message, letting the dataclasses do the validation.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass
from typing import Any
from urllib.parse import parse_qsl, urlencode

from .. import TABLE1, WAVELENGTHS, Road, VehicleParams
from ..figures.theme import theme_for
from ..params import FIELD_LIMITS, TRACK_WIDTH, check_real
from . import ids
from .compute import PMAP_SIZES
from .controls import Control
from .roads import (
    ROAD_DEFAULTS,
    ROAD_HELP,
    ROAD_SLIDERS,
    URL_KEYS,
    RideRoad,
    encode_road,
    parse_road_value,
    restore_road,
    ride_road,
    snap_lag,
)


def checked(value: Any) -> bool:
    """A checklist value (the list of ticked values) or a bool, as a bool."""
    return bool(value) if not isinstance(value, list | tuple) else "on" in value


TABLE1_P = TABLE1.p

#: The design card's sliders (ranges are the dashboard's, inside the engine's FIELD_LIMITS).
SLIDER_SPECS: dict[str, Control] = {
    c.id: c
    for c in (
        Control(ids.M, "Body mass m", "kg", 200.0, 800.0, 5.0, TABLE1.m, "{:.0f}"),
        Control(ids.P, "Mass-centre position p = b1/b", "-", 0.30, 0.70, 0.005, TABLE1_P, "{:.3f}"),
        Control(ids.K, "Suspension stiffness k", "N/m", 5000.0, 40000.0, 500.0, TABLE1.k, "{:.0f}"),
        Control(ids.C, "Suspension damping c", "N s/m", 0.0, 4000.0, 50.0, TABLE1.c, "{:.0f}"),
        Control(ids.KR, "Anti-roll stiffness kR", "N m/rad", 0.0, 50000.0, 500.0, TABLE1.kR, "{:.0f}"),
        Control(ids.Y0, "Road amplitude y0", "m", 0.001, 0.15, 0.001, 0.01, "{:.3f}"),  # (y0 = 0: no road)
        Control(ids.OMEGA, "Excitation frequency ω", "rad/s", 1.0, 100.0, 0.5, 8.0, "{:.1f}"),
        Control(ids.Y02, "Right-wheel amplitude y02", "m", 0.0, 0.15, 0.001, 0.01, "{:.3f}"),
        Control(ids.SPEED, "Vehicle speed v", "km/h", 5.0, 250.0, 1.0, 40.0, "{:.0f}"),
    )
}

#: The collapsed "more parameters" group (number boxes; the engine validates them).
MORE_SPECS: dict[str, Control] = {
    c.id: c
    for c in (
        Control(ids.IX, "Roll inertia Ix", "kg m²", *FIELD_LIMITS["Ix"][::2][:2], 10.0, TABLE1.Ix),
        Control(ids.M1, "Left wheel mass m1", "kg", *FIELD_LIMITS["m1"][::2][:2], 1.0, TABLE1.m1),
        Control(ids.M2, "Right wheel mass m2", "kg", *FIELD_LIMITS["m2"][::2][:2], 1.0, TABLE1.m2),
        Control(ids.KT, "Tyre stiffness kt", "N/m", *FIELD_LIMITS["kt"][::2][:2], 1000.0, TABLE1.kt),
        Control(ids.B, "Track width b = b1 + b2", "m", *FIELD_LIMITS["b"][::2][:2], 0.01, TRACK_WIDTH),
        Control(ids.T_END, "Simulated duration", "s", 1.0, 20.0, 0.5, 5.0),
    )
}

NUMERIC_SPECS: dict[str, Control] = {**SLIDER_SPECS, **MORE_SPECS}

PHASE_PAIRS = ("wheels", "body")
#: How a run starts: from rest (the paper), or on the converged steady state (:func:`halfcar.periodic_orbit`).
STARTS = ("rest", "steady")
#: The coordinates of the bifurcation diagram (URL ``coord=``), in the order of the state vector.
BIF_COORDS = ("x", "phi", "x1", "x2")
#: The grid sizes of the periodicity map (URL ``pgrid=``), coarse to fine.
PMAP_GRIDS = tuple(PMAP_SIZES)
DEFAULT_THRESHOLD = 1.2
#: Rollover band drawn on the roll view [deg] (Fig. 12 discussion: 7-10 degrees).
ROLLOVER_DEG = (7.0, 10.0)

#: Defaults of every control.
DEFAULTS: dict[str, Any] = {
    **{k: c.default for k, c in NUMERIC_SPECS.items()},
    ids.UNEQUAL: False,
    ids.PHASE_PAIR: "wheels",
    ids.WAVELENGTH: 8.0,
    ids.THRESHOLD: DEFAULT_THRESHOLD,
    ids.PRESENT: False,
    ids.VIEW: "time",
    ids.START: "rest",
    ids.WINDOW: False,
    ids.BIF_COORD: "x",
    ids.DRIVE: False,
    ids.PMAP_GRID: "medium",
    **ROAD_DEFAULTS,
}

#: The tooltip of every control: symbol, unit, meaning (and where it acts).
HELP: dict[str, str] = {
    ids.M: "m [kg] — mass of the car body (sprung mass) carried by the two suspensions",
    ids.P: "p = b1/b [-] — where the body's mass centre sits across the track: b1 from the left "
           "suspension, b2 = b − b1 from the right; 0.5 is the middle",
    ids.K: "k [N/m] — stiffness of each suspension spring (left and right alike)",
    ids.C: "c [N s/m] — damping coefficient of each suspension damper",
    ids.KR: "kR [N m/rad] — roll stiffness of the anti-roll bar: the moment it adds per radian of body roll",
    ids.Y0: "y0 [m] — amplitude of the sinusoidal road under both wheels, xr = y0 sin ωt",
    ids.OMEGA: "ω [rad/s] — road frequency: how fast the road goes up and down under the wheels "
               "(v = 3.6·T·ω/2π km/h on a road of wavelength T, eq. 13)",
    ids.Y02: "y02 [m] — road amplitude under the right wheel when the road is unequal (Fig. 3)",
    ids.SPEED: "v [km/h] — vehicle speed; with the wavelength T it sets ω = 2π·v/(3.6·T) (eq. 13)",
    ids.IX: "Ix [kg m²] — roll moment of inertia of the body about its mass centre",
    ids.M1: "m1 [kg] — mass of the left wheel (unsprung mass)",
    ids.M2: "m2 [kg] — mass of the right wheel (unsprung mass)",
    ids.KT: "kt [N/m] — tyre stiffness; the tyre only pushes, so a wheel whose tyre extends past its "
            "static compression x_T leaves the road",
    ids.B: "b = b1 + b2 [m] — track width between the two suspensions",
    ids.T_END: "t_end [s] — simulated duration of the time response, the phase portraits and the moving car",
    ids.UNEQUAL: "set the right-wheel road amplitude y02 on its own (Fig. 3) instead of y02 = y0",
    ids.START: "from rest: the paper's start at static equilibrium (a transient first); on the steady "
               "state: on the periodic orbit the motion settles on, so the run is steady from t = 0",
    ids.DRIVE: "drive at a speed: ω follows from the vehicle speed v and the road wavelength T by eq. 13",
    ids.WAVELENGTH: "T [m] — road wavelength: the distance after which the road profile repeats; "
                    "used by eq. 13 (speed axes and the speed input)",
    ids.PHASE_PAIR: "which pair of coordinates the phase portraits show",
    ids.THRESHOLD: "x/y0 [-] — body response above which a frequency (and its speed) is to be avoided",
    ids.WINDOW: "overlay the paper's measurement: the peak over the second half of a run from rest",
    ids.BIF_COORD: "the coordinate sampled once per road period in the bifurcation diagram",
    ids.PMAP_GRID: "grid of the periodicity map: " + ", ".join(
        f"{name} {w} ω × {r} y0" for name, (w, r) in PMAP_SIZES.items())
        + " cells — a finer grid takes longer (a background job; each amplitude row is cached)",
    ids.PRESENT: "presentation mode: larger text, one view at a time, the panel folded away, no timings",
    ids.VIEW: "the view presentation mode shows",
    **ROAD_HELP,
}


def omega_at_speed(speed: float, wavelength: float) -> float:
    """The road frequency of a vehicle speed on a wavelength, eq. 13 read backwards [rad/s].

    ``v = 3.6·T·ω/2π`` [km/h], so ``ω = 2π·v/(3.6·T)``.
    """
    return 2.0 * math.pi * float(speed) / (3.6 * float(wavelength))


def apply_drive(values: dict[str, Any]) -> str | None:
    """With the speed input on, set ``values[omega]`` from ``v`` and ``T`` (eq. 13), inside the ω slider.

    Returns a warning when the speed asks for a frequency outside the slider's range (then ω is
    the nearest end), else None.
    """
    if not values.get(ids.DRIVE):
        return None
    try:
        omega = omega_at_speed(float(values[ids.SPEED]), float(values[ids.WAVELENGTH]))
    except (TypeError, ValueError, ZeroDivisionError):
        return None
    if not math.isfinite(omega):
        return None
    spec = SLIDER_SPECS[ids.OMEGA]
    clipped = min(max(omega, spec.lo), spec.hi)
    values[ids.OMEGA] = round(clipped, 2)
    if clipped != omega:
        return (f"v = {float(values[ids.SPEED]):g} km/h on T = {float(values[ids.WAVELENGTH]):g} m is "
                f"ω = {omega:.1f} rad/s, outside {spec.lo:g}–{spec.hi:g} rad/s: ω set to {clipped:g}")
    return None


def mode_of(present: Any, screen: Any) -> dict[str, Any]:
    """The display mode every view is drawn in: presentation mode, a narrow (phone) screen, the theme key.

    ``screen`` comes from the browser (assets/screen.js): anything but ``{"narrow": true}`` is a wide
    screen.
    """
    on = checked(present)
    narrow = isinstance(screen, dict) and screen.get("narrow") is True
    return {"present": on, "narrow": narrow, "key": theme_for(on, narrow).key}


# --- URL query ------------------------------------------------------------------

_BOOL = {
    "1": True,
    "true": True,
    "yes": True,
    "on": True,
    "0": False,
    "false": False,
    "no": False,
    "off": False,
}


def _in_range(spec: Control, v: float) -> bool:
    lo_ok = v >= spec.lo if spec.id in SLIDER_SPECS or spec.id == ids.T_END else v > spec.lo
    return lo_ok and v <= spec.hi


#: Longest URL query parsed [characters] (the longest real one is ~200).
_MAX_QUERY = 4000


#: The text controls with a fixed set of values (besides ``phase`` and ``view``).
_CHOICES = {ids.START: STARTS, ids.BIF_COORD: BIF_COORDS, ids.PMAP_GRID: PMAP_GRIDS}


def _table1() -> dict[str, Any]:
    """Every control at its default: Table 1 on the equal road (the *Table 1* preset)."""
    return {**DEFAULTS, ids.Y02: DEFAULTS[ids.Y0]}


def parse_query(search: str | None) -> tuple[dict[str, Any], list[str]]:
    """Controls from a URL query string, with a message per bad value.

    Unknown keys and bad values are reported and replaced by the defaults.
    A ``y02`` in the query turns on the unequal road unless ``unequal=0``.

    Returns
    -------
    controls, warnings : dict, list of str
    """
    values = dict(DEFAULTS)
    warnings: list[str] = []
    if search is not None and not isinstance(search, str):
        return _table1(), ["the URL query must be text; using Table 1"]
    query = (search or "").lstrip("?")
    if len(query) > _MAX_QUERY:
        return _table1(), [f"the URL query is over {_MAX_QUERY} characters; using Table 1"]
    pairs = parse_qsl(query, keep_blank_values=True)
    counts: dict[str, int] = {}
    for k, _ in pairs:
        counts[k] = counts.get(k, 0) + 1
    warnings += [f"`{k}` is given {n} times; the last one counts" for k, n in counts.items() if n > 1]
    pairs = list(dict(pairs).items())  # each key once, with its last value
    seen = {k for k, _ in pairs}
    for key, raw in pairs:
        if key in NUMERIC_SPECS:
            spec = NUMERIC_SPECS[key]
            try:
                v = float(raw)
            except ValueError:
                warnings.append(f"`{key}={raw}` is not a number; using {spec.fmt.format(spec.default)}")
                continue
            if not math.isfinite(v):
                warnings.append(f"`{key}={raw}` is not a finite number; "
                                f"using {spec.fmt.format(spec.default)}")
                continue
            if not _in_range(spec, v):
                warnings.append(
                    f"`{key}={raw}` is outside [{spec.lo:g}, {spec.hi:g}] [{spec.unit}]; "
                    f"using {spec.fmt.format(spec.default)}"
                )
                continue
            values[key] = v
        elif key in (ids.UNEQUAL, ids.PRESENT, ids.WINDOW, ids.DRIVE):
            if raw.lower() in _BOOL:
                values[key] = _BOOL[raw.lower()]
            else:
                warnings.append(f"`{key}={raw}` must be 0 or 1; using {int(DEFAULTS[key])}")
        elif key == ids.PHASE_PAIR:
            if raw in PHASE_PAIRS:
                values[key] = raw
            else:
                warnings.append(f"`{key}={raw}` must be one of {', '.join(PHASE_PAIRS)}; using wheels")
        elif key == ids.VIEW:
            if raw in ids.VIEWS:
                values[key] = raw
            else:
                warnings.append(f"`{key}={raw}` must be one of {', '.join(ids.VIEWS)}; using time")
        elif key in _CHOICES:
            if raw in _CHOICES[key]:
                values[key] = raw
            else:
                choices = ", ".join(_CHOICES[key])
                warnings.append(f"`{key}={raw}` must be one of {choices}; using {DEFAULTS[key]}")
        elif key == ids.WAVELENGTH:
            try:
                v = float(raw)
            except ValueError:
                v = float("nan")
            if v in WAVELENGTHS:
                values[key] = v
            else:
                warnings.append(
                    f"`{key}={raw}` must be one of {', '.join(f'{w:g}' for w in WAVELENGTHS)} [m]; "
                    f"using {DEFAULTS[key]:g}"
                )
        elif key in URL_KEYS:
            parse_road_value(key, raw, values, warnings)
        elif key == ids.THRESHOLD:
            try:
                v = float(raw)
            except ValueError:
                v = float("nan")
            try:
                values[key] = check_real(key, v, THRESHOLD_LIMITS)
            except ValueError:
                warnings.append(f"`{key}={raw}` must be in (0, 100]; using {DEFAULTS[key]:g}")
        elif key == ids.BASE:
            continue  # the pinned design: read and checked by halfcar.ui.baseline
        else:
            warnings.append(f"unknown URL key `{key}` ignored")
    if ids.Y02 in seen and ids.UNEQUAL not in seen and values[ids.Y02] != DEFAULTS[ids.Y02]:
        values[ids.UNEQUAL] = True
    if not values[ids.UNEQUAL]:
        values[ids.Y02] = values[ids.Y0]
    if ids.SPEED in seen and ids.DRIVE not in seen:
        values[ids.DRIVE] = True
    note = apply_drive(values)
    if note:
        warnings.append(note)
    return values, warnings


def encode_query(values: dict[str, Any]) -> str:
    """The URL query (``?…``) carrying every control that differs from its default.

    ``y02`` is written only on an unequal road, ``v`` (which turns the speed input on) only
    with the speed input on, and then ``omega`` not at all (it follows from ``v`` and ``T``).
    """
    out: list[tuple[str, str]] = []
    for key, spec in NUMERIC_SPECS.items():
        if key == ids.Y02 and not values.get(ids.UNEQUAL):
            continue
        if key == ids.SPEED and not values.get(ids.DRIVE):
            continue
        if key == ids.OMEGA and values.get(ids.DRIVE):
            continue  # it follows from v and T
        v = values.get(key)
        if v is None:
            continue
        if key in (ids.Y02, ids.SPEED) or not _same(v, spec.default):
            out.append((key, _num(v)))
    for key in (ids.UNEQUAL, ids.PRESENT, ids.WINDOW):
        if bool(values.get(key)) != DEFAULTS[key]:
            out.append((key, "1" if values.get(key) else "0"))
    for key in (ids.PHASE_PAIR, ids.VIEW, ids.WAVELENGTH, ids.THRESHOLD, ids.START, ids.BIF_COORD,
                ids.PMAP_GRID):
        v = values.get(key)
        if v is not None and v != DEFAULTS[key]:
            out.append((key, _num(v) if isinstance(v, float | int) else str(v)))
    out.extend(encode_road(values))
    return "?" + urlencode(out) if out else ""


def _same(a: Any, b: float) -> bool:
    try:
        return abs(float(a) - b) <= 1e-12 * max(1.0, abs(b))
    except (TypeError, ValueError):
        return False


def _num(v: Any) -> str:
    try:
        return f"{float(v):.10g}"
    except (TypeError, ValueError):
        return str(v)


# --- params store ------------------------------------------------------------------


def assemble(values: dict[str, Any]) -> dict[str, Any]:
    """The params store from the controls: validated dataclasses as dicts, or an error.

    Returns
    -------
    dict
        ``{"vehicle": asdict(VehicleParams), "road": asdict(Road), "t_end": s,
        "start": "rest" | "steady", "y0": m, "token": str, "error": None}``, or
        ``{"error": message, ...}`` with ``vehicle``/``road`` set to None when an
        input is invalid.
    """
    store: dict[str, Any] = {
        "vehicle": None,
        "road": None,
        "t_end": None,
        "start": None,
        "y0": None,
        "ride": None,
        "token": None,
        "error": None,
    }
    try:
        for key, spec in NUMERIC_SPECS.items():
            v = values.get(key)
            if v is None or isinstance(v, bool) or not isinstance(v, int | float):
                raise ValueError(f"`{key}` ({spec.label}) must be a number [{spec.unit}], got {v!r}")
        y0 = float(values[ids.Y0])
        if y0 <= 0.0:
            raise ValueError(f"`y0` must be > 0 [m] to show responses relative to the road, got {y0!r}")
        vehicle = VehicleParams.from_ratio(
            float(values[ids.P]),
            float(values[ids.B]),
            m=float(values[ids.M]),
            Ix=float(values[ids.IX]),
            m1=float(values[ids.M1]),
            m2=float(values[ids.M2]),
            k=float(values[ids.K]),
            c=float(values[ids.C]),
            kt=float(values[ids.KT]),
            kR=float(values[ids.KR]),
        )
        y02 = float(values[ids.Y02]) if values.get(ids.UNEQUAL) else y0
        lag = check_real(ids.LAG, values.get(ids.LAG, DEFAULTS[ids.LAG]), ROAD_SLIDERS[ids.LAG].limits)
        road = Road(y01=y0, y02=y02, omega=float(values[ids.OMEGA]), phase=snap_lag(lag))
        t_end = float(values[ids.T_END])
        spec = MORE_SPECS[ids.T_END]
        if not spec.lo <= t_end <= spec.hi:
            raise ValueError(f"`t_end` must be in [{spec.lo:g}, {spec.hi:g}] [s], got {t_end!r}")
        start = check_start(values.get(ids.START, DEFAULTS[ids.START]))
    except ValueError as exc:
        store["error"] = str(exc)
        return store
    try:  # a road of the ride view that cannot be driven is the ride view's error only
        ride = ride_road(values, road, t_end, start).as_store()
    except ValueError as exc:
        ride = {"error": str(exc)}
    store.update(vehicle=dataclasses.asdict(vehicle), road=dataclasses.asdict(road), t_end=t_end,
                 start=start, y0=y0, ride=ride)
    store["token"] = token([store["vehicle"], store["road"], t_end, start])
    return store


def check_start(value: Any) -> str:
    """How a run starts, one of :data:`STARTS`, else ValueError."""
    if not isinstance(value, str) or value not in STARTS:
        raise ValueError(f"`start` must be one of {', '.join(STARTS)}, got {str(value)[:40]!r}")
    return value


def _floats(obj: Any) -> Any:
    """Integers as floats: a store that went through JSON (420.0 -> 420) hashes as before."""
    if isinstance(obj, dict):
        return {k: _floats(v) for k, v in obj.items() if k != "token"}
    if isinstance(obj, list | tuple):
        return [_floats(v) for v in obj]
    if isinstance(obj, int) and not isinstance(obj, bool):
        return float(obj)
    return obj


def token(obj: Any) -> str:
    """A short, stable hash of a JSON-able object (ints and floats alike, any ``token`` key ignored)."""
    return hashlib.sha1(json.dumps(_floats(obj), sort_keys=True).encode()).hexdigest()[:12]


#: The sub-stores, by what the views depend on.
SUBSTORES = ("time", "sweep", "vehicle", "point", "ride")


def split(store: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The params store cut by dependency, so that a view recomputes only when its inputs change.

    ``time``: vehicle, road, t_end, start (time response, phase portraits); ``sweep``:
    vehicle, y01, y02, phase (frequency response); ``vehicle``: vehicle (resonance
    speeds, lift-off curves); ``point``: y0, omega (the markers of the current
    point); ``ride``: vehicle and the road of the ride view (:mod:`.roads`).  Each
    has a ``token`` and an ``error`` (the same for all when the input is invalid).
    """
    if store.get("error"):
        bad = {"error": store["error"], "token": "error-" + token(store["error"])}
        return {k: dict(bad) for k in SUBSTORES}
    v, r = store["vehicle"], store["road"]
    subs = {
        "time": {"vehicle": v, "road": r, "t_end": store["t_end"], "start": store["start"]},
        "sweep": {"vehicle": v, "y01": r["y01"], "y02": r["y02"], "phase": r["phase"]},
        "vehicle": {"vehicle": v},
        "point": {"y0": store["y0"], "omega": r["omega"]},
        "ride": {"vehicle": v, "road": store["ride"]},
    }
    for d in subs.values():
        d["token"] = token(d)
        d["error"] = None
    ride_error = ride_error_of(store)
    if ride_error:
        subs["ride"] = {"error": ride_error, "token": "error-" + token(ride_error)}
    return subs


def ride_error_of(store: dict[str, Any]) -> str | None:
    """The message of a road of the ride view that cannot be driven (the other views are fine), or None."""
    ride = store.get("ride")
    return ride["error"] if isinstance(ride, dict) and isinstance(ride.get("error"), str) else None


def vehicle_of(store: dict[str, Any]) -> VehicleParams:
    """The VehicleParams of a valid store."""
    return VehicleParams(**store["vehicle"])


def road_of(store: dict[str, Any]) -> Road:
    """The Road of a valid store."""
    return Road(**store["road"])


# --- stores back into parameters -------------------------------------------------------
#
# A store comes back from the browser, i.e. from anyone who can post to
# ``/_dash-update-component``: it may be missing, not a dict, or a dict with
# missing or garbage keys.  :func:`restore` is the one place that turns it back
# into validated dataclasses (the same checks as the controls: VehicleParams,
# Road, check_real) or raises :class:`StoreError` with a message for the user.

#: Box of the speed-band threshold x/y0 (the URL's ``thr`` and the number box alike).
THRESHOLD_LIMITS = (0.0, False, 100.0, True, "-")
_T_END_LIMITS = (MORE_SPECS[ids.T_END].lo, True, MORE_SPECS[ids.T_END].hi, True, "s")
_Y0_LIMITS = (0.0, False, FIELD_LIMITS["y0"][2], True, "m")
#: The data keys of each store kind (besides ``token`` and ``error``).
STORE_KEYS = {
    "time": ("vehicle", "road", "t_end", "start"),
    "sweep": ("vehicle", "y01", "y02", "phase"),
    "vehicle": ("vehicle",),
    "point": ("y0", "omega"),
    "ride": ("vehicle", "road"),
    "store": ("vehicle", "road", "t_end", "start", "y0", "ride"),
}
_MAX_ERROR = 300
WAITING = "Waiting for the parameters\u2026"


class StoreError(ValueError):
    """A store that cannot be shown: not written yet, an invalid input, or malformed (forged).

    ``token`` is the token a view showing this message carries; ``invalid`` is
    True for an invalid input or a malformed store (False while waiting).
    """

    def __init__(self, message: str, token: str, invalid: bool = True) -> None:
        super().__init__(message)
        self.token = token
        self.invalid = invalid


@dataclass(frozen=True)
class Restored:
    """A store rebuilt into validated parameters; fields not in the store's kind are None.

    Parameters
    ----------
    kind : str
        one of :data:`STORE_KEYS`.
    token : str
        the token of the validated content (as :func:`split` computes it).
    vehicle : VehicleParams or None
    road : Road or None
    t_end : float or None
        simulated duration [s].
    start : str or None
        how the run starts, one of :data:`STARTS`.
    y01, y02 : float or None
        road amplitudes of the sweep [m].
    y0 : float or None
        road amplitude of the current point [m].
    omega : float or None
        frequency of the current point [rad/s].
    phase : float or None
        the right road's lag behind the left one of the sweep [rad].
    ride : RideRoad or None
        the road of the ride view (:mod:`.roads`).
    """

    kind: str
    token: str
    vehicle: VehicleParams | None = None
    road: Road | None = None
    t_end: float | None = None
    start: str | None = None
    y01: float | None = None
    y02: float | None = None
    y0: float | None = None
    omega: float | None = None
    phase: float | None = None
    ride: RideRoad | None = None


def _fields_dict(name: str, value: Any, cls: type) -> Any:
    names = [f.name for f in dataclasses.fields(cls)]
    if not isinstance(value, dict) or set(value) != set(names):
        raise ValueError(f"`{name}` must be an object with the fields {', '.join(names)}")
    return cls(**value)


def _restore_value(key: str, value: Any, kind: str = "") -> Any:
    if key == "vehicle":
        return _fields_dict("vehicle", value, VehicleParams)
    if key == "ride" and isinstance(value, dict) and set(value) == {"error"}:
        return None  # the params store of a road that cannot be driven: the ride view says so
    if (key == "road" and kind == "ride") or key == "ride":
        return restore_road(value)
    if key == "road":
        return _fields_dict("road", value, Road)
    if key == "t_end":
        return check_real("t_end", value, _T_END_LIMITS)
    if key == "y0":
        return check_real("y0", value, _Y0_LIMITS)
    if key == "start":
        return check_start(value)
    return check_real(key, value)  # y01, y02, omega, phase: their FIELD_LIMITS


def restore(sub: Any, kind: str) -> Restored:
    """Validate a (possibly forged) store of ``kind`` and rebuild its parameters.

    Parameters
    ----------
    sub : object
        the store as posted by the browser: a sub-store of :func:`split`
        (``kind`` "time", "sweep", "vehicle", "point") or the params store of
        :func:`assemble` (``kind`` "store").
    kind : str
        which store it is (a key of :data:`STORE_KEYS`).

    Returns
    -------
    Restored

    Raises
    ------
    StoreError
        ``None`` (not written yet), a store carrying an input error, or a store
        that is not what the server wrote: not a dict, keys missing or extra,
        a value refused by the parameter classes.
    """
    keys = STORE_KEYS[kind]
    if sub is None:
        raise StoreError(WAITING, "None", invalid=False)
    if not isinstance(sub, dict):
        raise StoreError(f"Invalid input: the {kind} parameters must be an object", "malformed")
    error = sub.get("error")
    if error is not None:
        if not isinstance(error, str):
            raise StoreError(f"Invalid input: the {kind} parameters are malformed", "malformed")
        error = error[:_MAX_ERROR]
        raise StoreError(f"Invalid input: {error}", "error-" + token(error))
    extra = set(sub) - set(keys) - {"token", "error"}
    missing = [k for k in keys if k not in sub]
    if extra or missing:
        raise StoreError(
            f"Invalid input: the {kind} parameters must have exactly the keys {', '.join(keys)}", "malformed"
        )
    try:
        values = {k: _restore_value(k, sub[k], kind) for k in keys}
    except ValueError as exc:
        raise StoreError(f"Invalid input: {str(exc)[:_MAX_ERROR]}", "malformed") from None
    plain = {k: v.as_store() if isinstance(v, RideRoad) else dataclasses.asdict(v)
             if dataclasses.is_dataclass(v) else v for k, v in values.items() if k != "ride"}
    if kind == "ride":
        values["ride"] = values.pop("road")
    tok = (token([plain["vehicle"], plain["road"], plain["t_end"], plain["start"]]) if kind == "store"
           else token(plain))
    return Restored(kind=kind, token=tok, **values)


def check_wavelength(value: Any) -> float:
    """The wavelength of the lift-off map's speed axis [m]: one of WAVELENGTHS, else StoreError."""
    choices = ", ".join(f"{w:g}" for w in WAVELENGTHS)
    try:
        v = check_real("T", value, (0.0, False, max(WAVELENGTHS), True, "m"))
    except ValueError as exc:
        raise StoreError(f"Invalid input: {str(exc)[:120]}; choose one of {choices} [m]", "T") from None
    if v not in WAVELENGTHS:
        raise StoreError(f"Invalid input: `T` must be one of {choices} [m], got {v!r}", "T")
    return v


def previous_subs(current: Any) -> dict[str, dict[str, Any]]:
    """The sub-stores of the params store the page holds, or ``{}`` if it is not a valid store."""
    try:
        restore(current, "store")
    except StoreError as exc:
        if not exc.invalid or exc.token == "malformed":
            return {}
    return split(current)


@dataclass(frozen=True)
class Visibility:
    """Which views are on screen (from assets/visibility.js, so possibly forged).

    ``visible`` is None until the page has measured it (then every view is
    drawn); ``stale`` are the visible views whose figure is not up to date.
    """

    visible: frozenset[str] | None
    stale: frozenset[str]

    def draws(self, view: str, only_visibility: bool) -> bool:
        """Whether ``view`` is to be drawn now: on screen, and stale if only the visibility changed."""
        if only_visibility:
            return view in self.stale
        return self.visible is None or view in self.visible


def visibility(value: Any) -> Visibility:
    """The :class:`Visibility` of the store's value; anything but the expected shape means "all"."""
    if not isinstance(value, dict):
        return Visibility(None, frozenset())

    def views(key: str) -> frozenset[str] | None:
        got = value.get(key)
        if not isinstance(got, list):
            return None
        return frozenset(v for v in got[: len(ids.VIEWS) * 4] if isinstance(v, str) and v in ids.VIEWS)

    return Visibility(views("visible"), views("stale") or frozenset())


def settled(visible: Any, settled_report: Any) -> Any:
    """The visibility store's value with no stale view once the page has reported them all drawn.

    assets/visibility.js numbers each report (``n``); once every view a report named stale is
    drawn, it writes that number to the settled store (``ids.SETTLED``) rather than a new report,
    which would fire every view's callback for nothing.  Both come from the browser: anything but
    a matching whole number leaves ``visible`` as it is.
    """
    n = visible.get("n") if isinstance(visible, dict) else None
    if (isinstance(n, int) and not isinstance(n, bool) and isinstance(settled_report, dict)
            and settled_report.get("n") == n):
        return {**visible, "stale": []}
    return visible
