"""The "Design studies" panel: parameter studies as background jobs with progress and cancel.

A study sweeps the frequency response (with and without separation) for
several values of one parameter of the current vehicle (the params store):

* mass centre ``p = b1/b`` (Figs. 14-15), equally spaced from/to/count;
* anti-roll stiffness ``kR`` [N m/rad] (Figs. 12-13), a list;
* road amplitude ``y0`` [m], a list.

It runs as a Dash background callback (``background=True``: DiskcacheManager
or CeleryManager, see :mod:`.background`), reporting after every sweep and
cancellable.  Each value's sweep goes through the result cache, so a study
run again, or one sharing values with an earlier one, is fast.

:func:`run_study` is the callback body as a plain function (tests call it
with a fake ``set_progress``); :func:`on_run_study` is the registered
callback.  Importing this module registers the callbacks.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from dash import ALL, ClientsideFunction, Input, Output, State, callback, clientside_callback, ctx, dcc, html

from .. import figures, studies
from ..cache import ResultCache
from ..params import check_real
from . import compute, ids
from .state import StoreError, restore, split

__all__ = ["DEFAULTS", "KINDS", "on_run_study", "parse_inputs", "run_study", "studies_panel"]

#: The studies: key -> (label, parameter unit).
KINDS = {
    "p": ("Mass centre p = b1/b", "-"),
    "kR": ("Anti-roll stiffness kR", "N m/rad"),
    "y0": ("Road amplitude y0", "m"),
}
#: Most values of one study (each is a 400-frequency sweep, ~0.1-0.3 s).
MAX_VALUES = 101
#: Initial values of the panel's inputs.
DEFAULTS: dict[str, Any] = {
    "kind": "kR",
    "p_from": 0.30,
    "p_to": 0.50,
    "p_count": 21,
    "kR": "25000, 1000",
    "y0": "0.02, 0.05, 0.1",
    "threshold": 7.0,
    # the road amplitude of the mass-centre and anti-roll studies: one at which the wheels leave the road
    # (the panel's default, 0.01 m, is below the static tyre compression: nothing would happen)
    "study_y0": 0.1,
}
_P_BOX = (0.0, False, 1.0, False, "-")
_KR_BOX = (0.0, True, 1e8, True, "N m/rad")
_Y0_BOX = (0.0, False, 1.0, True, "m")
_DEG_BOX = (0.0, False, 90.0, False, "deg")
_SPLIT = re.compile(r"[,;\s]+")
_STUDY = {"p": studies.mass_centre_study, "kR": studies.anti_roll_study, "y0": studies.amplitude_study}

SetProgress = Callable[[tuple[int, int, str]], None]


# --- inputs ----------------------------------------------------------------------------------


def _number(name: str, value: Any, box: tuple) -> float:
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise ValueError(f"`{name}` must be a number, got {value!r}") from None
    if value is None or isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"`{name}` must be a number, got {value!r}")
    return check_real(name, float(value), box)


def _list(name: str, text: Any, box: tuple) -> list[float]:
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"`{name}`: enter at least one value, separated by commas")
    values = []
    for item in (s for s in _SPLIT.split(text.strip()) if s):
        try:
            v = float(item)
        except ValueError:
            raise ValueError(f"`{name}`: {item!r} is not a number") from None
        values.append(check_real(name, v, box))
    if len(values) > MAX_VALUES:
        raise ValueError(f"`{name}`: at most {MAX_VALUES} values, got {len(values)}")
    return list(dict.fromkeys(values))  # each value once, in the order given


def parse_inputs(kind: Any, p_from: Any, p_to: Any, p_count: Any, kR_text: Any, y0_text: Any,
                 threshold_deg: Any) -> tuple[str, list[float], float]:
    """The study, its parameter values and the roll threshold [rad], or ValueError with a message.

    Parameters
    ----------
    kind : {"p", "kR", "y0"}
    p_from, p_to : float
        first and last mass-centre ratio [-], in (0, 1).
    p_count : int
        number of equally spaced p values, 1 to ``MAX_VALUES``.
    kR_text, y0_text : str
        comma-separated anti-roll stiffnesses [N m/rad] / road amplitudes [m].
    threshold_deg : float
        roll above which a frequency band is a danger zone [deg], in (0, 90).
    """
    if kind not in KINDS:
        raise ValueError(f"`study` must be one of {', '.join(KINDS)}, got {kind!r}")
    if kind == "p":
        lo = _number("p from", p_from, _P_BOX)
        hi = _number("p to", p_to, _P_BOX)
        count = _number("number of p values", p_count, (1.0, True, float(MAX_VALUES), True, "-"))
        if count != int(count):
            raise ValueError(f"`number of p values` must be a whole number, got {p_count!r}")
        if int(count) > 1 and not hi > lo:
            raise ValueError(f"`p to` must be larger than `p from` ({lo:g}), got {hi:g}")
        values = [float(v) for v in np.round(np.linspace(lo, hi, int(count)), 10)]
    elif kind == "kR":
        values = _list("kR", kR_text, _KR_BOX)
    else:
        values = _list("y0", y0_text, _Y0_BOX)
    threshold = math.radians(_number("roll threshold", threshold_deg, _DEG_BOX))
    return kind, values, threshold


# --- the job ---------------------------------------------------------------------------------


def _one(cache: ResultCache, kind: str, vehicle, y0: float, value: float):
    """One value's sweep, through the cache (a one-value study: the study's own validation and grid)."""
    if kind == "y0":
        result, hit = cache.call(_STUDY[kind], vehicle, (value,))
    else:
        result, hit = cache.call(_STUDY[kind], vehicle, (value,), y0)
    return result.sweeps[0], hit


def _error(text: str) -> html.Div:
    return html.Div(["⚠ ", text], className="error study-error", role="alert")


def _summary(study: studies.ParameterStudy, zones: list, threshold: float, hits: int,
             seconds: float) -> html.Div:
    sep = study.peaks(studies.ROLL_INDEX, True)
    lin = study.peaks(studies.ROLL_INDEX, False)
    unit = KINDS[study.parameter][1]
    head = html.Tr([
        html.Th(f"{study.parameter}" + ("" if unit == "-" else f" [{unit}]")),
        html.Th("S [rad/s]"),
        html.Th("peak roll, with separation"),
        html.Th("peak roll, linear"),
        html.Th(f"danger zones: roll > {math.degrees(threshold):.3g}° [rad/s]"),
    ])
    rows = []
    for v, s, a, b, z in zip(study.values, study.separation_points(), sep, lin, zones, strict=True):
        bands = ", ".join(f"{lo:.1f}–{hi:.1f}" for lo, hi in z) or "none"
        rows.append(html.Tr([
            html.Td(f"{v:.6g}"),
            html.Td("no lift-off" if s is None else f"{s:.2f}"),
            html.Td(f"{math.degrees(a):.2f}° ({a:.4g} rad)"),
            html.Td(f"{math.degrees(b):.2f}° ({b:.4g} rad)"),
            html.Td(bands),
        ]))
    n = len(study.values)
    note = [f"{n} sweep{'s' if n > 1 else ''} of 400 frequencies (1–100 rad/s)",
            html.Span(f" in {seconds:.1f} s, {hits} from the cache", className="dev"), "."]
    return html.Div(className="study-summary", children=[
        html.P(note, className="study-note"),
        html.Table(className="bands-table study-table", children=[html.Thead(head), html.Tbody(rows)]),
    ])


def run_study(set_progress: SetProgress, kind: Any, p_from: Any, p_to: Any, p_count: Any, kR_text: Any,
              y0_text: Any, threshold_deg: Any, store: Any,
              study_y0: Any = None) -> tuple[Any, Any, Any, dict, Any]:
    """Run a design study on the current vehicle (the body of :func:`on_run_study`).

    Parameters
    ----------
    set_progress : callable
        ``set_progress((done, total, text))`` before the first and after every sweep.
    kind, p_from, p_to, p_count, kR_text, y0_text, threshold_deg
        the panel's inputs (see :func:`parse_inputs`).
    store : dict
        the params store (``ids.STORE``): the vehicle and, for the p and kR
        studies without ``study_y0``, the road amplitude ``y0`` [m].
    study_y0 : float, optional
        the road amplitude of the p and kR studies [m] (the panel's field; by default 0.1 m, where
        the wheels leave the road).

    Returns
    -------
    (figure, summary figure, message, result style, inputs)
        the roll-vs-omega figure with the danger zones, the peak-roll figure
        (the amplitude-study figure for ``y0``), the summary table or an error
        message, the style of the result container (hidden on error), and the
        inputs the result is for (:func:`study_inputs`; the page marks the result
        stale when they change).
    """
    hidden = {"display": "none"}
    blank = figures.message_figure("No study result.", "Design study")
    done = study_inputs(kind, p_from, p_to, p_count, kR_text, y0_text, threshold_deg, study_y0, store)
    try:
        kind, values, threshold = parse_inputs(kind, p_from, p_to, p_count, kR_text, y0_text, threshold_deg)
        params = restore(store, "store")
        y0 = params.y0 if study_y0 is None else _number("study y0", study_y0, _Y0_BOX)
    except StoreError as exc:
        text = f"{exc} — fix the parameters on the left first." if exc.invalid else \
            "The parameters are not ready yet; run the study again in a moment."
        return blank, blank, _error(text), hidden, None
    except ValueError as exc:
        return blank, blank, _error(f"Invalid study input: {exc}"), hidden, None
    vehicle = params.vehicle
    label = KINDS[kind][0]
    total = len(values)
    # A connection of our own (in a worker process: diskcache or Celery), under the server's keys.
    shared = compute.get_cache()
    cache = shared.reopened()
    set_progress((0, total, f"{label}: 0 of {total} sweeps"))
    start = time.perf_counter()
    sweeps, hits = [], 0
    try:
        for i, value in enumerate(values):
            sw, hit = _one(cache, kind, vehicle, y0, value)
            sweeps.append(sw)
            hits += hit
            set_progress((i + 1, total, f"{label}: {i + 1} of {total} sweeps"))
    except ValueError as exc:  # a value the parameter classes refuse (e.g. p moving b1 out of range)
        return blank, blank, _error(f"Invalid study input: {exc}"), hidden, None
    seconds = time.perf_counter() - start
    set_progress((total, total, f"{label}: {total} of {total} sweeps, done in {seconds:.1f} s"))
    study = studies.ParameterStudy(parameter=kind, values=np.asarray(values, dtype=float),
                                   sweeps=tuple(sweeps), compute_seconds=seconds)
    zones = study.danger_zones(threshold)
    y0_text_ = "" if kind == "y0" else f", y0 = {y0:g} m"
    fig = figures.roll_study_figure(
        study, zones, threshold,
        title=f"{label}: roll against ω{y0_text_}; shaded: danger zones",
    )
    if kind == "y0":
        summary = figures.amplitude_study_figure(study)
    else:
        summary = figures.peak_roll_figure(
            study, title=f"Peak roll over 1–100 rad/s against {kind}{y0_text_}"
        )
    return fig, summary, _summary(study, zones, threshold, hits, seconds), {}, done


def study_inputs(kind: Any, p_from: Any, p_to: Any, p_count: Any, kR_text: Any, y0_text: Any,
                 threshold_deg: Any, study_y0: Any, store: Any) -> dict[str, Any]:
    """What a study result depends on, as the page can compare it: the panel's inputs and the vehicle.

    ``vehicle`` is the token of the vehicle sub-store (``ids.STORE_VEHICLE``), or None for a store
    that is not valid.
    """
    try:
        restore(store, "store")
        vehicle = split(store)["vehicle"]["token"]
    except (StoreError, KeyError, TypeError):
        vehicle = None
    return {"inputs": [kind, p_from, p_to, p_count, kR_text, y0_text, threshold_deg, study_y0],
            "vehicle": vehicle}


# --- layout ----------------------------------------------------------------------------------


def _field(label: str, unit: str, component, title: str | None = None) -> html.Label:
    return html.Label(className="study-field", title=title or f"{label}" + (f" [{unit}]" if unit else ""),
                      children=[
        html.Span([label, html.Span(f" [{unit}]", className="unit")] if unit else label), component,
    ])


def studies_panel() -> html.Section:
    """The "Design studies" card (below the views)."""
    d = DEFAULTS

    def num(id_, value, **kw):
        return dcc.Input(id=id_, type="number", value=value, step="any", className="number-input short", **kw)

    rows = [
        html.Div(id={"type": ids.STUDY_ROW, "index": "road"}, className="study-row", children=[
            _field("road amplitude y0 of the study", "m",
                   num(ids.STUDY_Y0, d["study_y0"], min=0.001, max=1.0)),
            html.Span("(the mass-centre and anti-roll studies; the wheels leave the road above ≈ 0.013 m)",
                      className="study-hint"),
        ]),
        html.Div(id={"type": ids.STUDY_ROW, "index": "p"}, className="study-row", children=[
            _field("p from", "-", num(ids.STUDY_P_FROM, d["p_from"], min=0.01, max=0.99)),
            _field("to", "-", num(ids.STUDY_P_TO, d["p_to"], min=0.01, max=0.99)),
            _field("number of values", "", num(ids.STUDY_P_COUNT, d["p_count"], min=1, max=MAX_VALUES)),
        ]),
        html.Div(id={"type": ids.STUDY_ROW, "index": "kR"}, className="study-row", children=[
            _field("kR values", "N m/rad", dcc.Input(id=ids.STUDY_KR_VALUES, type="text", value=d["kR"],
                                                   placeholder="e.g. 25000, 1000", className="study-list")),
        ]),
        html.Div(id={"type": ids.STUDY_ROW, "index": "y0"}, className="study-row", children=[
            _field("y0 values", "m", dcc.Input(id=ids.STUDY_Y0_VALUES, type="text", value=d["y0"],
                                             placeholder="e.g. 0.02, 0.05, 0.1", className="study-list")),
        ]),
    ]
    controls = html.Div(className="study-controls", children=[
        html.Div(className="study-row", children=[
            _field("Study", "", dcc.RadioItems(
                id=ids.STUDY_KIND, value=d["kind"], inline=True, className="study-kind",
                options=[{"label": f" {lab}", "value": k} for k, (lab, _) in KINDS.items()],
            )),
        ]),
        *rows,
        html.Div(className="study-row", children=[
            _field("danger zone: roll above", "deg",
                   num(ids.STUDY_THRESHOLD, d["threshold"], min=0.1, max=89)),
            html.Button("Run study", id=ids.STUDY_RUN, n_clicks=0, className="study-run",
                        title="one frequency sweep per value, as a background job"),
            html.Button("Cancel", id=ids.STUDY_CANCEL, n_clicks=0, disabled=True, className="study-cancel",
                        title="stop the study"),
            html.Label(className="study-progress", children=[
                html.Progress(id=ids.STUDY_PROGRESS, value=0, max=1),
                html.Span("idle", id=ids.STUDY_PROGRESS_TEXT, className="study-progress-text",
                          role="status"),
            ]),
        ]),
        html.P(className="study-hint", children=(
            "Uses the vehicle on the left; one frequency sweep, with and without separation, per value. "
            "Linear (wheels on the road) is drawn solid, with separation dashed, as everywhere.")),
    ])
    graph_config = {"displaylogo": False, "modeBarButtonsToRemove": ["lasso2d", "select2d"],
                    "toImageButtonOptions": {"format": "png", "scale": 2, "filename": "halfcar-study"}}
    return html.Section(id=ids.STUDY_PANEL, className="card study-panel", children=[
        html.Div(className="card-head", children=[
            html.H2("Design studies"),
            html.A("↑ back to the views", href="#root", className="jump-back"),
        ]),
        controls,
        html.Div(id=ids.STUDY_MESSAGE, className="study-message"),
        html.P(id=ids.STUDY_STALE, className="study-stale", role="status"),
        dcc.Store(id=ids.STUDY_DONE),
        html.Div(id=ids.STUDY_RESULT, style={"display": "none"}, className="study-result", children=[
            dcc.Graph(id=ids.STUDY_FIG, config=graph_config, className="study-graph"),
            dcc.Graph(id=ids.STUDY_FIG_SUMMARY, config=graph_config, className="study-graph"),
        ]),
    ])


# --- callbacks -------------------------------------------------------------------------------


@callback(
    Output({"type": ids.STUDY_ROW, "index": ALL}, "style"),
    Input(ids.STUDY_KIND, "value"),
)
def on_study_kind(kind: Any) -> list[dict]:
    """Show the input row of the chosen study only (an unknown kind hides them all).

    The rows come from the request's own output list, not from a State the
    client could forge to another length.
    """
    def shown(index: Any) -> bool:
        return index == kind or (index == "road" and kind in ("p", "kR"))

    return [{} if isinstance(out.get("id"), dict) and shown(out["id"].get("index")) else {"display": "none"}
            for out in ctx.outputs_list]


@callback(
    Output(ids.STUDY_FIG, "figure"),
    Output(ids.STUDY_FIG_SUMMARY, "figure"),
    Output(ids.STUDY_MESSAGE, "children"),
    Output(ids.STUDY_RESULT, "style"),
    Output(ids.STUDY_DONE, "data"),
    Input(ids.STUDY_RUN, "n_clicks"),
    State(ids.STUDY_KIND, "value"),
    State(ids.STUDY_P_FROM, "value"),
    State(ids.STUDY_P_TO, "value"),
    State(ids.STUDY_P_COUNT, "value"),
    State(ids.STUDY_KR_VALUES, "value"),
    State(ids.STUDY_Y0_VALUES, "value"),
    State(ids.STUDY_THRESHOLD, "value"),
    State(ids.STORE, "data"),
    State(ids.STUDY_Y0, "value"),
    background=True,
    running=[
        (Output(ids.STUDY_RUN, "disabled"), True, False),
        (Output(ids.STUDY_CANCEL, "disabled"), False, True),
    ],
    progress=[
        Output(ids.STUDY_PROGRESS, "value"),
        Output(ids.STUDY_PROGRESS, "max"),
        Output(ids.STUDY_PROGRESS_TEXT, "children"),
    ],
    cancel=[Input(ids.STUDY_CANCEL, "n_clicks")],
    prevent_initial_call=True,
)
def on_run_study(set_progress, n_clicks, kind, p_from, p_to, p_count, kR_text, y0_text, threshold, store,
                 study_y0):
    """Background job: the study with a progress report after each sweep (see :func:`run_study`)."""
    return run_study(set_progress, kind, p_from, p_to, p_count, kR_text, y0_text, threshold, store, study_y0)


# A cancelled study says so (the bar stops where it was); a result whose inputs changed since is marked
# stale, in the browser (assets/studies.js).
clientside_callback(
    ClientsideFunction(namespace="studies", function_name="cancelled"),
    Output(ids.STUDY_PROGRESS_TEXT, "children", allow_duplicate=True),
    Input(ids.STUDY_CANCEL, "n_clicks"),
    State(ids.STUDY_PROGRESS_TEXT, "children"),
    prevent_initial_call=True,
)

clientside_callback(
    ClientsideFunction(namespace="studies", function_name="stale"),
    Output(ids.STUDY_STALE, "children"),
    Output(ids.STUDY_RESULT, "className"),
    Input(ids.STUDY_DONE, "data"),
    Input(ids.STUDY_KIND, "value"),
    Input(ids.STUDY_P_FROM, "value"),
    Input(ids.STUDY_P_TO, "value"),
    Input(ids.STUDY_P_COUNT, "value"),
    Input(ids.STUDY_KR_VALUES, "value"),
    Input(ids.STUDY_Y0_VALUES, "value"),
    Input(ids.STUDY_THRESHOLD, "value"),
    Input(ids.STUDY_Y0, "value"),
    Input(ids.STORE_VEHICLE, "data"),
)
