"""The dashboard's component tree: controls on the left, views on the right."""

from __future__ import annotations

from collections.abc import Sequence

from dash import dcc, html

from .. import WAVELENGTHS
from . import ids
from .state import DEFAULTS, MORE_SPECS, PRESETS, SLIDER_SPECS, Control

GRAPH_CONFIG = {
    "displaylogo": False,
    "toImageButtonOptions": {"format": "png", "scale": 2},
    "modeBarButtonsToRemove": ["lasso2d", "select2d"],
}

_VIEW_LABELS = {
    "time": "Time response",
    "phase": "Phase portraits",
    "freq": "Frequency response",
    "speed": "Resonance speed",
    "liftoff": "Lift-off map",
}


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


def _card(view: str, tools: Sequence, graph_id: str, extra: Sequence = ()) -> html.Section:
    return html.Section(
        id={"type": ids.CARD, "index": view},
        className="card",
        children=[
            html.Div(
                className="card-head",
                children=[html.H2(_VIEW_LABELS[view]), html.Div(tools, className="tools")],
            ),
            dcc.Graph(
                id=graph_id,
                config={
                    **GRAPH_CONFIG,
                    "toImageButtonOptions": {
                        **GRAPH_CONFIG["toImageButtonOptions"],
                        "filename": f"halfcar-{view}",
                    },
                },
                className="graph",
            ),
            *extra,
        ],
    )


def views_panel() -> html.Main:
    """Right panel: status line, presentation view selector, the view cards."""
    status = html.Div(
        id=ids.STATUS,
        className="status",
        role="status",
        children=[
            html.Div(id=ids.STATUS_PARAMS, className="status-params"),
            html.Div(id=ids.STATUS_TIME, className="status-time"),
            html.Div(id=ids.STATUS_SWEEP, className="status-sweep"),
        ],
    )
    selector = dcc.RadioItems(
        id=ids.VIEW,
        value=DEFAULTS[ids.VIEW],
        inline=True,
        className="view-selector",
        options=[{"label": v, "value": k} for k, v in _VIEW_LABELS.items()],
    )
    cards = [
        _card(
            "time",
            [
                html.Button(
                    "Download time response (CSV)", id=ids.DOWNLOAD_TIME_BTN, n_clicks=0, className="download"
                )
            ],
            ids.FIG_TIME,
        ),
        _card(
            "phase",
            [
                dcc.RadioItems(
                    id=ids.PHASE_PAIR,
                    value=DEFAULTS[ids.PHASE_PAIR],
                    inline=True,
                    options=[
                        {"label": " wheels x1, x2 (Fig. 5)", "value": "wheels"},
                        {"label": " body x, roll φ (Fig. 6)", "value": "body"},
                    ],
                )
            ],
            ids.FIG_PHASE,
        ),
        _card(
            "freq",
            [
                html.Button(
                    "Download sweep (CSV)", id=ids.DOWNLOAD_SWEEP_BTN, n_clicks=0, className="download"
                )
            ],
            ids.FIG_FREQ,
        ),
        _card(
            "speed",
            [
                html.Label(
                    [
                        "avoid x/y0 above ",
                        dcc.Input(
                            id=ids.THRESHOLD,
                            type="number",
                            value=DEFAULTS[ids.THRESHOLD],
                            min=0.01,
                            step=0.05,
                            debounce=True,
                            className="number-input short",
                        ),
                    ]
                )
            ],
            ids.FIG_SPEED,
            extra=[html.Div(id=ids.BANDS_TABLE, className="bands")],
        ),
        _card(
            "liftoff",
            [
                html.Label(
                    [
                        "speed axis for wavelength T ",
                        dcc.Dropdown(
                            id=ids.WAVELENGTH,
                            value=DEFAULTS[ids.WAVELENGTH],
                            clearable=False,
                            options=[{"label": f"{w:g} m", "value": w} for w in WAVELENGTHS],
                            className="dropdown",
                        ),
                    ]
                )
            ],
            ids.FIG_LIFTOFF,
        ),
    ]
    from .studies import studies_panel  # the "Design studies" card, below the views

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
            dcc.Store(id=ids.VISIBLE),
            dcc.Download(id=ids.DOWNLOAD_TIME),
            dcc.Download(id=ids.DOWNLOAD_SWEEP),
            header,
            html.Div(className="body", children=[controls_panel(), views_panel()]),
        ],
    )


def bands_table(rows: Sequence[tuple[float, Sequence[float], str]], peaks: Sequence[float]) -> html.Table:
    """The speed-band table: per wavelength, the speed at each resonance and the bands to avoid.

    Parameters
    ----------
    rows : sequence of (wavelength [m], speeds at each resonance [km/h], bands text)
    peaks : the resonance frequencies [rad/s], for the column heads
    """
    head = html.Tr(
        [
            html.Th("T [m]"),
            *[html.Th(f"v at ω0{k + 1} = {w:.2f} rad/s [km/h]") for k, w in enumerate(peaks)],
            html.Th("speeds to avoid [km/h]"),
        ]
    )
    body = [
        html.Tr([html.Td(f"{T:g}"), *[html.Td(f"{v:.1f}") for v in speeds], html.Td(text)])
        for T, speeds, text in rows
    ]
    return html.Table(className="bands-table", children=[html.Thead(head), html.Tbody(body)])
