"""The dashboard's component tree: controls on the left, views on the right.

The view cards come from the registered views (:mod:`.views`), the "Design
studies" card from :mod:`.studies`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence

from dash import dcc, html

from . import ids
from .state import DEFAULTS, MORE_SPECS, PRESETS, SLIDER_SPECS, Control, preset_view
from .studies import studies_panel
from .views import VIEWS, figure_ids


def _marks(spec: Control) -> dict:
    return {spec.lo: {"label": spec.fmt.format(spec.lo)}, spec.hi: {"label": spec.fmt.format(spec.hi)}}


def value_label_id(control_id: str) -> str:
    """Id of the span showing a slider's current value (updated while dragging)."""
    return f"{control_id}-value"


def _slider(spec: Control) -> html.Div:
    unit = "" if spec.unit == "-" else f" {spec.unit}"
    return html.Div(
        className="control",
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
                marks=_marks(spec),
                updatemode="mouseup",
                tooltip={"placement": "bottom", "template": "{value}" + unit},
                allow_direct_input=False,
                className="slider",
            ),
        ],
    )


def _number(spec: Control) -> html.Div:
    return html.Div(
        className="control number",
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


def _section(title: str, children: Sequence) -> html.Section:
    return html.Section(className="panel-section", children=[html.H3(title), *children])


def controls_panel() -> html.Aside:
    """Left panel: presets, design sliders, excitation, more parameters."""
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
        dcc.Checklist(
            id=ids.UNEQUAL,
            options=[{"label": " unequal road (set y02 on its own, Fig. 3)", "value": "on"}],
            value=[],
            className="checklist",
        ),
        _slider(SLIDER_SPECS[ids.Y02]),
        html.Div(
            className="control start",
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
    ]
    more = html.Details(
        id=ids.MORE_DETAILS,
        className="more",
        children=[
            html.Summary("More parameters"),
            *[_number(MORE_SPECS[k]) for k in ids.MORE],
        ],
    )
    return html.Aside(
        className="controls",
        children=[
            _section("Presets", [presets]),
            _section("Design", design),
            _section("Road", road),
            more,
        ],
    )


def views_panel() -> html.Main:
    """Right panel: status line, presentation view selector, the view cards, the design studies."""
    status = html.Div(
        id=ids.STATUS,
        className="status",
        role="status",
        children=[
            html.Div(id=ids.STATUS_PARAMS, className="status-params"),
            *[html.Div(id=v.status, className=v.status) for v in VIEWS if v.status],
        ],
    )
    selector = dcc.RadioItems(
        id=ids.VIEW,
        value=DEFAULTS[ids.VIEW],
        inline=True,
        className="view-selector",
        options=[{"label": v.label, "value": v.key} for v in VIEWS],
    )
    cards = [v.card() for v in VIEWS]
    return html.Main(className="views", children=[status, selector, *cards, studies_panel()])


def build_layout() -> html.Div:
    """The whole page."""
    header = html.Header(
        className="topbar",
        children=[
            html.H1("Half-car wheel\u2013road separation lab"),
            html.Span(
                "Quy et al. (2025), 4-DOF roll-plane half-car with tyres that leave the road",
                className="subtitle",
            ),
            dcc.Checklist(
                id=ids.PRESENT,
                options=[{"label": " Presentation mode", "value": "on"}],
                value=[],
                className="present-toggle",
            ),
        ],
    )
    return html.Div(
        id=ids.ROOT,
        className="app",
        children=[
            dcc.Location(id=ids.URL, refresh=False),
            dcc.Store(id=ids.STORE),
            *[dcc.Store(id=i) for i in (ids.STORE_TIME, ids.STORE_SWEEP, ids.STORE_VEHICLE, ids.STORE_POINT)],
            html.Div(id=ids.VIEW_TOKENS, hidden=True),
            html.Div(json.dumps(figure_ids()), id=ids.VIEW_FIGURES, hidden=True),
            html.Div(json.dumps({name: preset_view(name) for name in PRESETS}), id=ids.PRESET_VIEWS,
                     hidden=True),
            dcc.Store(id=ids.PRESET_SCROLL),
            dcc.Store(id=ids.VISIBLE),
            header,
            html.Div(className="body", children=[controls_panel(), views_panel()]),
        ],
    )
