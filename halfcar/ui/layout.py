"""The dashboard's component tree: a top bar, the control panel, the views.

The view cards come from the registered views (:mod:`.views`; a view and
its companion share a row: the moving car beside the time response), the
"Design studies" card from :mod:`.studies`.  On a wide screen the panel is
a column on the left that can be folded away (``ids.PANEL_TOGGLE``); on a
phone it is a drawer over the page.  Presentation mode folds it, shows one
view (with its companion) at a time and its selector in the top bar.  Every
control has a tooltip (:data:`.state.HELP`): its symbol, unit and meaning.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence

from dash import dcc, html

from .. import WAVELENGTHS
from . import ids
from .presets import PRESETS, preset_view
from .roads import KINDS, ROAD_CHOICES, ROAD_NUMBERS, ROAD_SLIDERS
from .state import DEFAULTS, HELP, MORE_SPECS, SLIDER_SPECS, Control
from .studies import studies_panel
from .views import VIEWS, figure_ids

#: The views' names in the presentation-mode selector (one line in the top bar).
SHORT = {"time": "Time", "car": "Car", "phase": "Phase", "ride": "Ride", "freq": "Frequency",
         "bifurcation": "Bifurcation", "speed": "Speeds", "liftoff": "Lift-off",
         "periodicity": "Periodicity", "compare": "Compare"}
#: The phase-lag slider's marks [rad] and their labels.
LAG_MARKS = {-math.pi: "−π", -math.pi / 2: "−π/2", 0.0: "0", math.pi / 2: "π/2", math.pi: "π"}


def _marks(spec: Control) -> dict:
    return {spec.lo: {"label": spec.fmt.format(spec.lo)}, spec.hi: {"label": spec.fmt.format(spec.hi)}}


def value_label_id(control_id: str) -> str:
    """Id of the span showing a slider's current value (updated while dragging)."""
    return f"{control_id}-value"


def _slider(spec: Control, marks: dict[float, str] | None = None) -> html.Div:
    unit = "" if spec.unit == "-" else f" {spec.unit}"
    return html.Div(
        className="control",
        title=HELP.get(spec.id, spec.label),
        children=[
            html.Label(
                htmlFor=spec.id,
                className="slider-label",
                children=[
                    html.Span([spec.label, html.Span(f" [{spec.unit}]", className="unit")]),
                    html.Span(
                        spec.fmt.format(spec.default) + unit, id=value_label_id(spec.id), className="value"
                    ),
                ],
            ),
            dcc.Slider(
                id=spec.id,
                min=spec.lo,
                max=spec.hi,
                step=spec.step,
                value=spec.default,
                marks=_marks(spec) if marks is None else {k: {"label": v} for k, v in marks.items()},
                updatemode="mouseup",
                # No value tooltip: the label above follows the thumb (formatted, with its unit), and a
                # tooltip covered the next slider's label and ran out of the panel ("3.141592653589793 rad").
                allow_direct_input=False,
                className="slider",
            ),
        ],
    )


def _number(spec: Control) -> html.Div:
    return html.Div(
        className="control number",
        title=HELP.get(spec.id, spec.label),
        children=[
            html.Label(
                htmlFor=spec.id, children=[spec.label, html.Span(f" [{spec.unit}]", className="unit")]
            ),
            dcc.Input(
                id=spec.id,
                type="number",
                value=spec.default,
                step="any",
                debounce=True,
                className="number-input",
            ),
        ],
    )


def _radio(control: str, label: str, options: Sequence[tuple[str, str]] | None = None,
           inline: bool = True) -> html.Div:
    """A labelled radio group of the road selector (``options``: value, label; default its choices)."""
    choices = options or [(c, c) for c in ROAD_CHOICES[control]]
    return html.Div(
        className="control radio-row",
        title=HELP.get(control, label),
        children=[
            html.Label(label, htmlFor=control),
            dcc.RadioItems(id=control, value=DEFAULTS[control], inline=inline, className="radio",
                           options=[{"label": f" {text}", "value": value} for value, text in choices]),
        ],
    )


def road_selector() -> html.Div:
    """The road of the ride view: its kind, and each kind's inputs (shown for the selected kind only)."""
    return html.Div(
        id=ids.ROAD_SELECT,
        className="control road-select kind-sine",
        children=[
            _radio(ids.ROAD, "Road of the ride view", list(KINDS.items())),
            html.P("The sine road above, over the simulated duration: the run of the time response.",
                   className="readout road-inputs road-sine"),
            html.Div(className="road-inputs road-profile", children=[_slider(ROAD_SLIDERS[ids.RIDE_SPEED])]),
            html.Div(className="road-inputs road-iso", children=[
                _radio(ids.ISO_CLASS, "ISO 8608 class (A very good … H very poor)"),
                _number(ROAD_NUMBERS[ids.ISO_LENGTH]),
                _number(ROAD_NUMBERS[ids.SEED]),
                _radio(ids.TRACKS, "Right track"),
            ]),
            html.Div(className="road-inputs road-bump", children=[
                _slider(ROAD_SLIDERS[ids.BUMP_LEN]),
                _slider(ROAD_SLIDERS[ids.BUMP_H]),
                _radio(ids.BUMP_WHEELS, "Under"),
            ]),
            html.Div(className="road-inputs road-pothole", children=[
                _slider(ROAD_SLIDERS[ids.HOLE_LEN]),
                _slider(ROAD_SLIDERS[ids.HOLE_D]),
                _radio(ids.HOLE_WHEELS, "Under"),
            ]),
        ],
    )


def _section(title: str, children: Sequence) -> html.Section:
    return html.Section(className="panel-section", children=[html.H3(title), *children])


def controls_panel() -> html.Aside:
    """The control panel: presets, design sliders, road and speed, more parameters."""
    presets = html.Div(
        className="presets",
        children=[
            html.Button(
                p.label,
                id={"type": ids.PRESET, "index": p.name},
                n_clicks=0,
                title=p.description,
                className="preset",
            )
            for p in PRESETS.values()
        ]
        + [
            html.Button(
                "Reset", id=ids.RESET, n_clicks=0, title="all controls back to Table 1", className="reset"
            )
        ],
    )
    design = [_slider(SLIDER_SPECS[k]) for k in (ids.M, ids.P, ids.K, ids.C, ids.KR)]
    road = [
        _slider(SLIDER_SPECS[ids.Y0]),
        _slider(SLIDER_SPECS[ids.OMEGA]),
        html.Div(
            className="control drive",
            title=HELP[ids.DRIVE],
            children=[
                dcc.Checklist(
                    id=ids.DRIVE,
                    options=[{"label": " set ω from a vehicle speed (eq. 13: v = 3.6·T·ω/2π)",
                              "value": "on"}],
                    value=[],
                    className="checklist",
                ),
                html.Div(className="drive-inputs", children=[
                    _slider(SLIDER_SPECS[ids.SPEED]),
                    html.Label(
                        className="control inline",
                        title=HELP[ids.WAVELENGTH],
                        children=[
                            html.Span(["Road wavelength T", html.Span(" [m]", className="unit")]),
                            dcc.Dropdown(
                                id=ids.WAVELENGTH,
                                value=DEFAULTS[ids.WAVELENGTH],
                                clearable=False,
                                searchable=False,
                                options=[{"label": f"{w:g} m", "value": w} for w in WAVELENGTHS],
                                className="dropdown",
                            ),
                        ],
                    ),
                    html.Div(id=ids.OMEGA_READOUT, className="readout", role="status"),
                ]),
            ],
        ),
        html.Div(
            className="control",
            title=HELP[ids.UNEQUAL],
            children=[dcc.Checklist(
                id=ids.UNEQUAL,
                options=[{"label": " unequal road (set y02 on its own, Fig. 3)", "value": "on"}],
                value=[],
                className="checklist",
            )],
        ),
        _slider(SLIDER_SPECS[ids.Y02]),
        _slider(ROAD_SLIDERS[ids.LAG], LAG_MARKS),
        html.Div(
            className="control start",
            title=HELP[ids.START],
            children=[
                html.Label("Time response and phase portraits start", htmlFor=ids.START),
                dcc.RadioItems(
                    id=ids.START,
                    value=DEFAULTS[ids.START],
                    options=[
                        {"label": " from rest (the paper)", "value": "rest"},
                        {"label": " on the steady state (converged orbit)", "value": "steady"},
                    ],
                    className="radio",
                ),
            ],
        ),
        road_selector(),
    ]
    more = html.Details(
        id=ids.MORE_DETAILS,
        className="more",
        children=[
            html.Summary("More parameters"),
            *[_number(MORE_SPECS[k]) for k in ids.MORE],
        ],
    )
    head = html.Div(className="panel-head", children=[
        html.Span("Controls", className="panel-title"),
        html.Button("✕", id=ids.PANEL_CLOSE, n_clicks=0, className="panel-close",
                    title="fold the controls away", **{"aria-label": "close the controls"}),
    ])
    return html.Aside(
        id="controls-panel",
        className="controls",
        children=[
            head,
            _section("Presets", [presets]),
            _section("Compare and share", compare_controls()),
            _section("Design", design),
            _section("Road", road),
            more,
        ],
    )


def compare_controls() -> list:
    """Pin / Unpin the baseline of the A/B comparison (:mod:`.baseline`), and copy the page's link."""
    return [
        html.Div(className="pin-row", children=[
            html.Button("Pin this design", id=ids.PIN, n_clicks=0, className="pin",
                        title="keep the current car (vehicle and road) as the baseline: every view draws "
                              "it in grey and the comparison card compares it with what you change to; the "
                              "link carries it (base=)"),
            html.Button("Unpin", id=ids.UNPIN, n_clicks=0, className="unpin", disabled=True,
                        title="forget the baseline"),
            html.Span(className="copy-link", title="copy the link to this page (every control and the "
                                                   "baseline are in it) to the clipboard", children=[
                dcc.Clipboard(id=ids.COPY_LINK, className="clipboard", title="copy link"),
                html.Span("copy link", className="copy-label"),
            ]),
        ]),
        html.P(id=ids.PIN_NOTE, className="pin-note", role="status"),
    ]


def _cards() -> list:
    """The view cards in registry order; a view and its companion in one row."""
    out: list = []
    done: set[str] = set()
    by_key = {v.key: v for v in VIEWS}
    for v in VIEWS:
        if v.key in done:
            continue
        done.add(v.key)
        if v.companion and v.companion in by_key and v.companion not in done:
            done.add(v.companion)
            out.append(html.Div(className="card-row", children=[v.card(), by_key[v.companion].card()]))
        else:
            out.append(v.card())
    return out


def views_panel() -> html.Main:
    """The status line, the view cards, the design studies."""
    status = html.Div(
        id=ids.STATUS,
        className="status",
        role="status",
        children=[
            html.Div(id=ids.STATUS_PARAMS, className="status-params"),
            *[html.Div(id=v.status, className=v.status) for v in VIEWS if v.status],
        ],
    )
    return html.Main(className="views", children=[status, *_cards(), studies_panel()])


def build_layout() -> html.Div:
    """The whole page."""
    selector = dcc.RadioItems(
        id=ids.VIEW,
        value=DEFAULTS[ids.VIEW],
        inline=True,
        className="view-selector",
        options=[{"label": SHORT.get(v.key, v.label), "value": v.key} for v in VIEWS],
    )
    header = html.Header(
        className="topbar",
        children=[
            html.Button("☰ Controls", id=ids.PANEL_TOGGLE, n_clicks=0, className="panel-toggle",
                        title="show or fold away the control panel", **{"aria-controls": "controls-panel"}),
            html.H1([html.Span("Half-car wheel\u2013road separation lab", className="long"),
                     html.Span("Half-car lab", className="short")]),
            html.Span(
                "Quy et al. (2025), 4-DOF roll-plane half-car with tyres that leave the road",
                className="subtitle",
            ),
            html.Div(selector, className="selector-wrap", title=HELP[ids.VIEW]),
            html.A("Design studies ↓", href="#study-panel", id=ids.STUDIES_LINK, className="jump",
                   title="jump to the design studies at the end of the page"),
            html.Div(
                title=HELP[ids.PRESENT],
                children=dcc.Checklist(
                    id=ids.PRESENT,
                    options=[{"label": " Presentation mode", "value": "on"}],
                    value=[],
                    className="present-toggle",
                ),
            ),
        ],
    )
    return html.Div(
        id=ids.ROOT,
        className="app panel-open",
        children=[
            dcc.Location(id=ids.URL, refresh=False),
            dcc.Store(id=ids.STORE),
            dcc.Store(id=ids.BASELINE),
            *[dcc.Store(id=i) for i in (ids.STORE_TIME, ids.STORE_SWEEP, ids.STORE_VEHICLE, ids.STORE_POINT,
                                        ids.STORE_RIDE)],
            dcc.Store(id=ids.SCREEN),
            dcc.Store(id=ids.MODE),
            dcc.Store(id=ids.PANEL),
            html.Div(id=ids.VIEW_TOKENS, hidden=True),
            html.Div(id=ids.FIRST_DRAWN, hidden=True),
            html.Div(json.dumps(figure_ids()), id=ids.VIEW_FIGURES, hidden=True),
            html.Div(json.dumps({name: preset_view(name) for name in PRESETS}), id=ids.PRESET_VIEWS,
                     hidden=True),
            html.Div(json.dumps({v.key: v.companion for v in VIEWS if v.companion}), id="view-companions",
                     hidden=True),
            dcc.Store(id=ids.PRESET_SCROLL),
            dcc.Store(id=ids.VISIBLE),
            dcc.Store(id=ids.SETTLED),
            header,
            html.Div(className="body", children=[
                controls_panel(),
                html.Div(id=ids.PANEL_SHADE, className="panel-shade", n_clicks=0),
                views_panel(),
            ]),
        ],
    )
