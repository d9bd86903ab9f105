"""The pinned design (the baseline of an A/B comparison): its URL encoding and its validation.

Pure Python (no dash), like :mod:`.state`.  A baseline is the car (vehicle
and road) as the controls held it when *Pin this design* was pressed.  It is
kept, in the page (``ids.BASELINE``) and in the URL alike, as one text::

    base=k:15000,c:800,y0:0.1,omega:20

a comma-separated list of ``key:value`` items whose keys are the URL keys of
the design and road controls (:data:`BASE_KEYS`, the same names as the
sliders' own ``?k=…``): ``y0`` and ``omega`` always, every other control
only where it differs from its default (Table 1), ``y02`` only on an unequal
road.  The values are written with ``repr``, the shortest text that reads
back to the same double, so a pinned design's results are the cache's
results of that design (cache hits).  The simulated duration and how a run
starts are not part of a design: the baseline's time response uses the
current ones, so both are on the same time axis.

Decoding (:func:`decode`) checks what the main URL checks -- every key
known and given once, every value a number inside its control's range,
``y0 > 0`` -- and then the parameter classes themselves; anything else is a
:class:`ValueError` with a message that names the item, which the page shows
in the status line before dropping the baseline.

The baseline's results come from the same cached compute functions as the
current design's (:mod:`.compute`); :func:`recall` keeps the last few in
memory as well, since a baseline stays the same over every change of a
comparison and each view reads it again (a read from the disk cache and its
unpickling, each time, otherwise).
"""

from __future__ import annotations

import dataclasses
import math
import threading
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any
from urllib.parse import parse_qsl, quote

from ..params import Road, VehicleParams
from . import ids
from .roads import ROAD_SLIDERS
from .state import DEFAULTS, NUMERIC_SPECS, assemble, token

__all__ = ["BASE_KEYS", "MAX_TEXT", "Baseline", "baseline_of", "decode", "encode", "from_query", "pin",
           "recall", "recall_cached", "summary", "with_query"]

#: The controls a baseline holds, in the order they are written: the design, then the road.
BASE_KEYS = (ids.M, ids.P, ids.K, ids.C, ids.KR, ids.IX, ids.M1, ids.M2, ids.KT, ids.B, ids.Y0, ids.OMEGA,
             ids.Y02, ids.LAG)
#: Written whatever their value (a baseline is never an empty text).
_ALWAYS = (ids.Y0, ids.OMEGA)
#: Longest baseline text accepted [characters] (13 items of ~25 characters at most).
MAX_TEXT = 600


@dataclass(frozen=True)
class Baseline:
    """A validated baseline.

    Parameters
    ----------
    text : str
        its canonical encoding (:func:`encode`), what the URL and the page store carry.
    values : dict
        the control values it sets (:data:`BASE_KEYS`, plus ``unequal``).
    vehicle : VehicleParams
    road : Road
        the harmonic road (amplitudes [m], frequency [rad/s]).
    token : str
        a short hash of ``vehicle`` and ``road`` (part of the token of every view that shows it).
    """

    text: str
    values: dict[str, Any]
    vehicle: VehicleParams
    road: Road
    token: str

    @property
    def y0(self) -> float:
        """The left (or both) road amplitude [m]."""
        return self.road.y01


def _spec(key: str) -> Any:
    """The range and unit of a baseline key: a design/road slider, or the road's phase lag."""
    return ROAD_SLIDERS[key] if key == ids.LAG else NUMERIC_SPECS[key]


def _num(v: float) -> str:
    text = repr(float(v))
    return text[:-2] if text.endswith(".0") else text


def encode(values: dict[str, Any]) -> str:
    """The baseline text of control values (see the module docstring); ValueError if they are invalid.

    Parameters
    ----------
    values : dict
        control values by control id, as :func:`.state.assemble` takes them.
    """
    store = assemble(values)
    if store["error"]:
        raise ValueError(store["error"])
    items = []
    for key in BASE_KEYS:
        if key == ids.Y02:
            if not values.get(ids.UNEQUAL) or float(values[ids.Y02]) == float(values[ids.Y0]):
                continue
        elif key not in _ALWAYS and float(values[key]) == float(DEFAULTS[key]):
            continue
        items.append(f"{key}:{_num(values[key])}")
    return ",".join(items)


def _parse(text: Any) -> dict[str, float]:
    if not isinstance(text, str):
        raise ValueError("the baseline must be a text of key:value items")
    if not text.strip():
        raise ValueError("the baseline is empty")
    if len(text) > MAX_TEXT:
        raise ValueError(f"the baseline is over {MAX_TEXT} characters")
    got: dict[str, float] = {}
    for item in text.split(","):
        key, sep, raw = item.strip().partition(":")
        shown = item.strip()[:40]
        if not sep:
            raise ValueError(f"`{shown}` is not a key:value item")
        if key not in BASE_KEYS:
            raise ValueError(f"unknown key `{key[:20]}` (known: {', '.join(BASE_KEYS)})")
        if key in got:
            raise ValueError(f"`{key}` is given twice")
        spec = _spec(key)
        try:
            v = float(raw)
        except ValueError:
            raise ValueError(f"`{shown}` is not a number") from None
        closed = key in ids.SLIDERS or key == ids.LAG  # a slider's lower end is a value it takes
        if not math.isfinite(v) or not (v >= spec.lo if closed else v > spec.lo) or v > spec.hi:
            raise ValueError(f"`{shown}` is outside [{spec.lo:g}, {spec.hi:g}] [{spec.unit}]")
        got[key] = v
    return got


def decode(text: Any) -> Baseline:
    """The :class:`Baseline` of a text (from the URL or the page), or ValueError saying what is wrong."""
    got = _parse(text)
    values = {**DEFAULTS, **got, ids.UNEQUAL: ids.Y02 in got}
    if ids.Y02 not in got:
        values[ids.Y02] = values[ids.Y0]
    values[ids.DRIVE] = False
    store = assemble(values)
    if store["error"]:
        raise ValueError(store["error"])
    vehicle = VehicleParams(**store["vehicle"])
    road = Road(**store["road"])
    base = {k: values[k] for k in BASE_KEYS}
    base[ids.UNEQUAL] = values[ids.UNEQUAL]
    return Baseline(encode(values), base, vehicle, road,
                    token([dataclasses.asdict(vehicle), dataclasses.asdict(road)]))


def baseline_of(data: Any) -> Baseline | None:
    """The baseline the page holds (``ids.BASELINE``'s data), or None: none pinned, or not a valid one.

    The page's store comes from the browser (possibly forged): an invalid one
    is treated as no baseline here; the state callback reports and drops it.
    """
    if data is None:
        return None
    try:
        return decode(data)
    except ValueError:
        return None


def pin(values: dict[str, Any]) -> str:
    """The baseline text of the current controls (ValueError if they are not a valid design)."""
    return encode({k: values.get(k) for k in (*NUMERIC_SPECS, ids.LAG, ids.UNEQUAL)})


def summary(base: Baseline) -> str:
    """The baseline in words, for the control panel: what differs from Table 1, and its road."""
    parts = []
    for key in BASE_KEYS:
        if key == ids.Y02 and not base.values[ids.UNEQUAL]:
            continue
        v = base.values[key]
        if key in _ALWAYS or key == ids.Y02 or float(v) != float(DEFAULTS[key]):
            spec = _spec(key)
            unit = "" if spec.unit == "-" else f" {spec.unit}"
            name = {ids.OMEGA: "ω", ids.KR: "kR"}.get(key, key)
            if key == ids.LAG:
                v = round(float(v), 4)
            parts.append(f"{name} = {float(v):g}{unit}")
    road = ("y0 ", "ω ", "y02 ", "lag ")
    design = [p for p in parts if not p.startswith(road)]
    return (", ".join(design) if design else "Table 1") + "; road " + ", ".join(
        p for p in parts if p.startswith(road))


def from_query(search: Any) -> tuple[str | None, list[str]]:
    """The baseline a URL query carries (its canonical text, or None) and a warning per bad one.

    A bad ``base=`` is reported and dropped (never an error): the page then has no baseline.
    """
    if not isinstance(search, str) or len(search) > 4000:
        return None, []
    texts = [raw for key, raw in parse_qsl(search.lstrip("?"), keep_blank_values=True) if key == ids.BASE]
    if not texts:
        return None, []
    if len(texts) > 1:
        return None, [f"`{ids.BASE}` is given {len(texts)} times; no baseline pinned"]
    try:
        return decode(texts[0]).text, []
    except ValueError as exc:
        return None, [f"baseline `{ids.BASE}={texts[0][:60]}` dropped: {str(exc)[:200]}"]


def with_query(query: str, text: str | None) -> str:
    """The URL query ``query`` (``?…`` or "") with the baseline ``text`` appended as ``base=`` (if any).

    The items' ``:`` and ``,`` are written as they are (both are allowed in a query), so the
    address stays readable.
    """
    if not text:
        return query
    item = f"{ids.BASE}={quote(text, safe=':,')}"
    return f"{query}&{item}" if query else f"?{item}"


#: How many baseline results :func:`recall` keeps in memory (a few baselines' worth of views).
RECALL_SIZE = 32
_recalled: OrderedDict[tuple, Any] = OrderedDict()
_recall_lock = threading.Lock()


def recall(func: Callable[..., Any], *args: Any) -> Any:
    """``func(*args).result`` for a compute function of :mod:`.compute` (a :class:`~.compute.Computed`),
    kept in memory (least recently used first out, :data:`RECALL_SIZE`).

    The arguments are validated parameters (frozen dataclasses, floats, strings): hashable and
    the whole key, as for the disk cache.  A ValueError is raised again every time (not kept).
    """
    key = (func.__module__, func.__qualname__, *args)
    with _recall_lock:
        if key in _recalled:
            _recalled.move_to_end(key)
            return _recalled[key]
    result = func(*args).result
    with _recall_lock:
        _recalled[key] = result
        while len(_recalled) > RECALL_SIZE:
            _recalled.popitem(last=False)
    return result


def recall_cached(func: Callable[..., Any], look: Callable[..., Any], *args: Any) -> tuple[bool, Any]:
    """What :func:`recall` would give for ``func(*args)``, but never computed: ``(found, result)``.

    ``look`` is the look-only twin of ``func`` in :mod:`.compute` (``cached_steady_sweep`` for
    ``steady_sweep``): a :class:`~.compute.Computed` if the cache has the result, else None.  A
    result found either way is kept in memory under ``func``'s key, as :func:`recall` keeps it.
    ``found`` tells a missing result from a result that is None (a baseline without S).
    """
    key = (func.__module__, func.__qualname__, *args)
    with _recall_lock:
        if key in _recalled:
            _recalled.move_to_end(key)
            return True, _recalled[key]
    got = look(*args)
    if got is None:
        return False, None
    with _recall_lock:
        _recalled[key] = got.result
        while len(_recalled) > RECALL_SIZE:
            _recalled.popitem(last=False)
    return True, got.result
