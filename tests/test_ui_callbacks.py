"""Dashboard callbacks and views as plain functions (no browser): state, views, invalid input, export."""

from __future__ import annotations

import io
import json
import math
import re

import numpy as np
import pytest
from dash import html, no_update

import halfcar
from halfcar import figures
from halfcar.cache import ResultCache
from halfcar.ui import callbacks as cb
from halfcar.ui import compute, ids, presets, state, views
from halfcar.ui.protocol import DashSession, flask_transport
from halfcar.ui.views.freq import freq_view, sweep_csv, window_csv
from halfcar.ui.views.liftoff import liftoff_view
from halfcar.ui.views.phase import phase_view
from halfcar.ui.views.speed import speed_view
from halfcar.ui.views.time import time_csv, time_view

TIME_COLUMNS = ["t", "x", "phi", "x1", "x2", "x_dot", "phi_dot", "x1_dot", "x2_dot", "xr1", "xr2", "I1", "I2"]
SWEEP_COLUMNS = [
    "omega",
    "x_linear",
    "phi_linear",
    "x1_linear",
    "x2_linear",
    "x_separation",
    "phi_separation",
    "x1_separation",
    "x2_separation",
    "airborne1",
    "airborne2",
]


@pytest.fixture(autouse=True, scope="module")
def private_cache(tmp_path_factory):
    compute.set_cache(ResultCache(tmp_path_factory.mktemp("cache")))
    yield
    compute.set_cache(None)


def _store(query: str = "") -> dict:
    values, warnings = state.parse_query(query)
    assert warnings == []
    return state.assemble(values)


def _sub(store: dict | None, key: str) -> dict | None:
    """The sub-store ``key`` of a params store, as the views receive it."""
    return state.split(store)[key] if store else None


def _text(component) -> str:
    """All text inside a dash component tree."""
    if component is None:
        return ""
    if isinstance(component, str | int | float):
        return str(component)
    if isinstance(component, list | tuple):
        return " ".join(_text(c) for c in component)
    return _text(getattr(component, "children", None))


# --- URL and state -----------------------------------------------------------------------------


def test_page_load_parses_the_query_into_controls_and_store():
    out = cb.sync_state(None, "?y0=0.1&omega=20&kR=1000", {}, None)
    assert out["controls"][ids.Y0] == 0.1 and out["controls"][ids.OMEGA] == 20.0
    assert out["controls"][ids.Y02] == 0.1  # follows y0
    assert out["y02_disabled"] is True
    store = out["store"]
    assert store["error"] is None
    assert store["road"] == {"y01": 0.1, "y02": 0.1, "omega": 20.0, "phase": 0.0}
    assert store["vehicle"]["kR"] == 1000.0
    assert store["vehicle"]["b1"] + store["vehicle"]["b2"] == pytest.approx(halfcar.TRACK_WIDTH)
    assert out["search"] == "?kR=1000&y0=0.1&omega=20"  # canonical order
    assert cb.sync_state(None, out["search"], {}, None)["search"] is no_update
    assert out["message"] == []


def test_bad_query_values_are_reported_and_replaced_by_defaults():
    out = cb.sync_state(None, "?m=abc&y0=5&omega=20&zzz=1&T=3", {}, None)
    c = out["controls"]
    assert c[ids.M] == halfcar.TABLE1.m
    assert c[ids.Y0] == state.DEFAULTS[ids.Y0]
    assert c[ids.OMEGA] == 20.0
    assert c[ids.WAVELENGTH] == 8.0
    text = _text(out["message"])
    for fragment in ("m=abc", "y0=5", "zzz", "T=3"):
        assert fragment in text
    assert out["store"]["error"] is None
    assert out["search"] == "?omega=20"  # the URL is cleaned


@pytest.mark.parametrize(("query", "m", "said"), [
    ("?m=NaN", 420.0, "`m=NaN` is not a finite number; using 420"),
    ("?m=-inf", 420.0, "`m=-inf` is not a finite number; using 420"),
    ("?m=1e3&m=300", 300.0, "`m` is given 2 times; the last one counts"),  # no "using 420" for the first
])
def test_a_value_that_is_not_finite_or_given_twice_is_reported_as_such(query, m, said):
    values, warnings = state.parse_query(query)
    assert values[ids.M] == m and warnings == [said]


def test_query_round_trip_carries_every_control():
    values = presets.preset_controls("fig3")
    values.update(
        {
            ids.M: 500.0,
            ids.P: 0.4,
            ids.T_END: 8.0,
            ids.PHASE_PAIR: "body",
            ids.WAVELENGTH: 16.0,
            ids.THRESHOLD: 0.8,
            ids.PRESENT: True,
            ids.VIEW: "freq",
            ids.KT: 150000.0,
        }
    )
    search = state.encode_query(values)
    back, warnings = state.parse_query(search)
    assert warnings == []
    assert back == values
    assert "y02=0.02" in search and "unequal=1" in search


@pytest.mark.parametrize("name", list(presets.PRESETS))
def test_presets_set_their_figure_inputs(name):
    out = cb.sync_state({"type": ids.PRESET, "index": name}, "", {}, None)
    expected = {**state.DEFAULTS, **presets.PRESETS[name].values}
    c = cb.from_widgets(out["controls"])
    for key, value in presets.PRESETS[name].values.items():
        assert c[key] == value
    road = out["store"]["road"]
    assert road["y01"] == expected[ids.Y0] and road["omega"] == expected[ids.OMEGA]
    assert road["y02"] == (expected[ids.Y02] if expected[ids.UNEQUAL] else expected[ids.Y0])


def test_paper_preset_values():
    assert presets.PRESETS["fig2"].values[ids.Y0] == 0.01 and presets.PRESETS["fig2"].values[ids.OMEGA] == 8.0
    assert presets.PRESETS["fig3"].values[ids.Y02] == 0.02
    assert presets.PRESETS["fig4"].values[ids.Y0] == 0.1 and presets.PRESETS["fig4"].values[ids.OMEGA] == 20.0
    assert presets.PRESETS["fig5"].values[ids.OMEGA] == 30.0 and presets.PRESETS["fig6"].values[ids.Y0] == 0.1
    assert presets.PRESETS["fig13"].values[ids.KR] == 1000.0


def test_reset_restores_table1():
    out = cb.sync_state(ids.RESET, "?y0=0.1&m=600", {}, None)
    v = state.vehicle_of(out["store"])
    assert v == halfcar.VehicleParams.from_ratio(halfcar.TABLE1.p, halfcar.TRACK_WIDTH)
    assert v.b1 == pytest.approx(halfcar.TABLE1.b1)
    assert out["search"] == ""


def test_moving_a_control_rewrites_store_and_url_and_y02_follows_y0():
    first = cb.sync_state(None, "", {}, None)
    widgets = {k: v for k, v in first["controls"].items()}
    widgets[ids.Y0] = 0.05
    out = cb.sync_state(ids.Y0, "", widgets, first["store"])
    assert out["controls"][ids.Y02] == 0.05
    assert out["controls"][ids.M] is no_update
    assert out["store"]["road"]["y02"] == 0.05
    assert out["search"] == "?y0=0.05"
    # a view-only control does not rewrite the store (no recomputation)
    widgets[ids.PHASE_PAIR] = "body"
    again = cb.sync_state(ids.PHASE_PAIR, "?y0=0.05", widgets, out["store"])
    assert again["store"] is no_update
    assert "phase=body" in again["search"]


def test_unequal_road_keeps_its_own_right_amplitude():
    values = presets.preset_controls("fig3")
    widgets = cb.to_widgets(values)
    out = cb.sync_state(ids.Y02, "", widgets, None)
    assert out["store"]["road"] == {"y01": 0.01, "y02": 0.02, "omega": 8.0, "phase": 0.0}
    assert out["y02_disabled"] is False


# --- invalid input ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("key", "value", "match"),
    [
        (ids.IX, -1.0, "`Ix` must be >= 0.001"),
        (ids.M1, 0.0, "`m1` must be >= 0.001"),
        (ids.KT, None, "`kt`"),
        (ids.B, float("inf"), "`b`"),
        (ids.Y0, 0.0, "`y0` must be > 0"),
        (ids.T_END, 50.0, "`t_end`"),
    ],
)
def test_invalid_input_gives_a_message_in_status_and_every_view(key, value, match):
    widgets = cb.to_widgets(presets.preset_controls("table1"))
    widgets[key] = value
    out = cb.sync_state(key, "", widgets, None)
    store = out["store"]
    assert store["error"] is not None and re.search(re.escape(match), store["error"])
    assert "Invalid input" in _text(out["message"])
    fig, status = time_view(_sub(store, "time"))
    assert "Invalid input" in fig.layout.annotations[0].text and status == []
    assert "Invalid input" in phase_view(_sub(store, "time")).layout.annotations[0].text
    fig, status = freq_view(_sub(store, "sweep"), _sub(store, "point"))
    assert "Invalid input" in fig.layout.annotations[0].text
    fig, _table = speed_view(_sub(store, "vehicle"), 1.2)
    assert "Invalid input" in fig.layout.annotations[0].text
    assert (
        "Invalid input"
        in liftoff_view(_sub(store, "vehicle"), _sub(store, "point"), 8.0).layout.annotations[0].text
    )
    assert time_csv(store) is None and sweep_csv(store) is None and window_csv(store) is None


def test_a_store_not_yet_written_shows_a_waiting_message():
    fig, _ = time_view(_sub(None, "time"))
    assert "Waiting" in fig.layout.annotations[0].text


# --- views -------------------------------------------------------------------------------------------


def _lift_offs(status) -> tuple[int, int]:
    m = re.search(r"lift-offs: left (\d+), right (\d+)", _text(status))
    assert m, _text(status)
    return int(m.group(1)), int(m.group(2))


def test_time_view_reports_lift_off_for_fig4_inputs():
    # Fig. 4: y0 = 0.1 m is far above the static compression x_T ~ 0.013 m, both wheels fly
    store = _store("?y0=0.1&omega=20")
    assert store["y0"] > max(halfcar.TABLE1.static_compressions)
    fig, status = time_view(_sub(store, "time"))
    left, right = _lift_offs(status)
    assert left > 0 and right > 0
    assert "airborne: left" in _text(status)
    assert re.search(r"cache (hit|miss)", _text(status))
    assert fig.layout.meta["token"] == views.view_tokens(state.split(store))["time"]
    assert any("airborne" in (tr.name or "") for tr in fig.data)


def test_time_view_reports_no_lift_off_for_fig2_inputs():
    store = _store("?y0=0.01&omega=8")
    _fig, status = time_view(_sub(store, "time"))
    assert _lift_offs(status) == (0, 0)
    assert "stay on the road" in _text(status)


def test_second_identical_request_is_a_cache_hit():
    store = _store("?y0=0.07&omega=17")
    _, first = time_view(_sub(store, "time"))
    _, second = time_view(_sub(store, "time"))
    assert "cache miss" in _text(first) and "cache hit" in _text(second)
    _, s1 = freq_view(_sub(store, "sweep"), _sub(store, "point"))
    _, s2 = freq_view(_sub(store, "sweep"), _sub(store, "point"))
    assert "cache miss" in _text(s1) and "cache hit" in _text(s2)


def test_phase_view_switches_between_fig5_and_fig6():
    store = _store("?y0=0.1&omega=30")
    wheels = phase_view(_sub(store, "time"), "wheels")
    body = phase_view(_sub(store, "time"), "body")
    assert "Fig. 5" in wheels.layout.title.text and "Fig. 6" in body.layout.title.text
    assert "x1 [m]" == wheels.layout.xaxis.title.text and "φ [°]" == body.layout.xaxis2.title.text  # degrees
    assert "Fig. 5" in phase_view(_sub(store, "time"), "nonsense").layout.title.text


def test_freq_view_marks_the_separation_point_of_the_sweep():
    store = _store("?y0=0.1&omega=20")
    fig, status = freq_view(_sub(store, "sweep"), _sub(store, "point"))
    sw = compute.sweep(state.vehicle_of(store), store["road"]["y01"], store["road"]["y02"]).result
    S = sw.separation_omega
    assert S is not None and f"ω = {S:.1f} rad/s" in _text(status)
    assert any(s.type == "line" and s.x0 == pytest.approx(S) for s in fig.layout.shapes)
    assert any(s.type == "line" and s.x0 == 20.0 for s in fig.layout.shapes)  # current omega
    # at y0 = 0.01 m the wheels stay down well past Fig. 2's 8 rad/s
    _, low = freq_view(_sub(_store("?y0=0.01"), "sweep"), _sub(_store("?y0=0.01"), "point"))
    m = re.search(r"S: ω = ([\d.]+)", _text(low))
    assert m is None or float(m.group(1)) > 8.0


def test_speed_view_table_gives_eq13_speeds_per_wavelength():
    store = _store("")
    _fig, children = speed_view(_sub(store, "vehicle"), 1.2)
    table = next(c for c in children if isinstance(c, html.Table))
    rows = table.children[1].children
    assert len(rows) == len(halfcar.WAVELENGTHS)
    res = halfcar.resonances(halfcar.VehicleParams(**store["vehicle"]))
    for row, T in zip(rows, halfcar.WAVELENGTHS, strict=True):
        cells = [c.children for c in row.children]
        assert float(cells[0]) == T
        for k, w in enumerate(res.body_peaks):
            assert float(cells[1 + k]) == pytest.approx(3.6 * T * w / (2 * math.pi), abs=0.05)
    # the paper: T = 8 m meets the first resonance (~6 rad/s) at about 28 km/h
    assert 26 < float(rows[4].children[1].children) < 31


def test_speed_view_falls_back_on_a_bad_threshold():
    _fig, children = speed_view(_sub(_store(""), "vehicle"), -3)
    assert "must be a number > 0" in _text(children)


def test_liftoff_view_marks_the_current_point():
    store = _store("?y0=0.05&omega=25")
    fig = liftoff_view(_sub(store, "vehicle"), _sub(store, "point"), 16.0)
    marks = [tr for tr in fig.data if tr.name == "current (ω, y0)"]
    assert float(marks[0].x[0]) == 25.0 and float(marks[0].y[0]) == 0.05
    assert float(marks[1].x[0]) == pytest.approx(3.6 * 16 * 25 / (2 * math.pi))


def test_presentation_mode_enlarges_figures_and_is_kept_by_presets_and_reset():
    store = _store("")
    small, _ = time_view(_sub(store, "time"), [])
    big, _ = time_view(_sub(store, "time"), ["on"])
    assert big.layout.font.size > small.layout.font.size
    assert big.layout.meta["token"].endswith("|p") and small.layout.meta["token"].endswith("|n")
    phone, _ = time_view(_sub(store, "time"), {"present": False, "narrow": True})
    assert phone.layout.meta["token"].endswith("|c")
    first = cb.sync_state(None, "?present=1", {}, None)
    assert first["mode"] == {"present": True, "narrow": False, "key": "p"}
    assert json.loads(first["tokens"])["time"].endswith("|p")
    widgets = dict(first["controls"])
    for trigger in ({"type": ids.PRESET, "index": "fig9"}, ids.RESET):
        out = cb.sync_state(trigger, first["search"], widgets, first["store"], None, first["mode"])
        # a preset does not leave the mode: the checkbox is not set again, it stays ticked
        assert out["controls"][ids.PRESENT] is no_update, trigger
        assert "present=1" in out["search"] and out["mode"] is no_update
    preset = cb.sync_state({"type": ids.PRESET, "index": "fig9"}, "", widgets, None)
    assert preset["controls"][ids.VIEW] == "freq"
    # switching it off (or onto a phone) is a new mode: the views on screen are redrawn in it
    widgets[ids.PRESENT] = []
    out = cb.sync_state(ids.PRESENT, "?present=1", widgets, first["store"], None, first["mode"])
    assert out["mode"]["key"] == "n" and out["_mode_changed"] and out["search"] == ""
    drawn = cb.state_views(out["_values"], out["_subs"], out["_old"], {"visible": ["time"], "stale": []},
                           out["_mode"], True)
    assert drawn["time"].layout.meta["token"].endswith("|n") and drawn["freq"] is no_update
    out = cb.sync_state(ids.SCREEN, "", widgets, first["store"], {"narrow": True}, out["mode"])
    assert out["mode"]["key"] == "c"


def test_speed_input_sets_omega_by_eq13():
    widgets = cb.to_widgets(presets.preset_controls("table1"))
    widgets[ids.DRIVE], widgets[ids.SPEED], widgets[ids.WAVELENGTH] = ["on"], 80.0, 8.0
    out = cb.sync_state(ids.SPEED, "", widgets, None)
    omega = 2 * math.pi * 80.0 / (3.6 * 8.0)
    assert out["controls"][ids.OMEGA] == pytest.approx(omega, abs=0.005)
    assert out["store"]["road"]["omega"] == pytest.approx(omega, abs=0.005) and out["omega_disabled"]
    assert out["search"] == "?v=80&drive=1" or "v=80" in out["search"]
    values, warnings = state.parse_query(out["search"])
    assert values[ids.DRIVE] and values[ids.OMEGA] == pytest.approx(omega, abs=0.005) and warnings == []
    widgets[ids.SPEED], widgets[ids.WAVELENGTH] = 250.0, 1.0  # 436 rad/s: beyond the slider
    out = cb.sync_state(ids.SPEED, "", widgets, None)
    assert out["controls"][ids.OMEGA] == 100.0 and "outside 1–100 rad/s" in _text(out["message"])


# --- export ------------------------------------------------------------------------------------------


def _csv(download: dict) -> tuple[list[str], np.ndarray]:
    """The column names and the numbers of a CSV download, under its ``#`` header block."""
    text = download["content"]
    lines = text.splitlines()
    n_head = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    header = lines[n_head].split(",")
    return header, np.loadtxt(io.StringIO(text), delimiter=",", skiprows=n_head + 1)


def _header(download: dict) -> list[str]:
    """The ``#`` lines of a CSV download, without the ``# ``."""
    return [line[2:] for line in download["content"].splitlines() if line.startswith("#")]


@pytest.mark.parametrize("which", ["time", "steady", "window"])
def test_csv_downloads_say_what_they_were_computed_for(which):
    store = _store("?y0=0.1&omega=20&k=15000&p=0.4&unequal=1&y02=0.05")
    download = {"time": time_csv, "steady": sweep_csv, "window": window_csv}[which](store)
    head = _header(download)
    assert head[0] == f"halfcar {halfcar.__version__}"
    car = halfcar.VehicleParams.from_ratio(0.4, 1.45, k=15000.0)  # the link's vehicle, built here
    for name, unit in [("m", "kg"), ("k", "N/m"), ("c", "N s/m"), ("kt", "N/m"), ("kR", "N m/rad"),
                       ("b1", "m"), ("b2", "m"), ("Ix", "kg m^2")]:
        line = next(x for x in head if x.startswith(f"{name} = "))
        assert float(line.split("=")[1].split("[")[0]) == getattr(car, name) and line.endswith(f"[{unit}]")
    road = next(x for x in head if x.startswith("road: "))
    assert "y01 = 0.1 m" in road and "y02 = 0.05 m" in road
    if which == "time":
        assert "omega = 20.0 rad/s" in road and any(x.startswith("duration: 5.0 s") for x in head)
    else:
        assert "omega 1-100 rad/s (400 frequencies)" in road


def test_time_csv_has_the_cli_columns_at_full_resolution():
    store = _store("?y0=0.1&omega=20")
    header, data = _csv(time_csv(store))
    assert header == TIME_COLUMNS
    resp = compute.time_response(state.vehicle_of(store), state.road_of(store), store["t_end"]).result
    assert data.shape == (len(resp.t), len(TIME_COLUMNS))  # not decimated
    assert np.allclose(data[:, 3], resp.q[:, 2], rtol=1e-9, atol=1e-15)
    assert set(np.unique(data[:, 11])) <= {0.0, 0.05} and set(np.unique(data[:, 12])) <= {0.0, -0.05}


def test_sweep_csvs_have_the_cli_columns():
    store = _store("?y0=0.1")
    download = window_csv(store)  # the paper's window measurement: `sweep` of the CLI
    header, data = _csv(download)
    assert header == SWEEP_COLUMNS
    assert data.shape == (compute.OMEGA_POINTS, len(SWEEP_COLUMNS))
    assert download["filename"].endswith(".csv") and "window" in download["filename"]
    download = sweep_csv(store)  # the steady state: `sweep --response steady`
    header, data = _csv(download)
    assert header == [*SWEEP_COLUMNS, "period", "stable"]
    assert data.shape == (compute.OMEGA_POINTS, len(SWEEP_COLUMNS) + 2)
    assert set(np.unique(data[:, -1])) <= {0.0, 1.0} and (data[:, -2] >= 0).all()
    assert "steady" in download["filename"]


# --- partial updates ------------------------------------------------------------------------------


def test_moving_omega_rewrites_only_the_time_and_point_substores():
    first = cb.sync_state(None, "?y0=0.05", {}, None)
    widgets = dict(first["controls"])
    widgets[ids.OMEGA] = 21.0
    out = cb.sync_state(ids.OMEGA, "?y0=0.05", widgets, first["store"])
    subs = out["subs"]
    assert subs["sweep"] is no_update and subs["vehicle"] is no_update
    assert subs["time"]["road"]["omega"] == 21.0 and subs["point"]["omega"] == 21.0
    import json

    expected = json.loads(out["tokens"])
    assert expected["freq"] == f"{first['subs']['sweep']['token']}:{subs['point']['token']}|n"


def test_point_only_updates_are_patches_that_move_the_markers():
    store = _store("?y0=0.05&omega=25")
    sweep, point, vehicle = _sub(store, "sweep"), _sub(store, "point"), _sub(store, "vehicle")
    full, _ = freq_view(sweep, point)
    moved = state.split(_store("?y0=0.05&omega=30"))["point"]
    patch, status = freq_view(sweep, moved, point_only=True)
    assert status is no_update
    ops = patch.to_plotly_json()["operations"]
    targets = {tuple(op["location"]): op["params"]["value"] for op in ops}
    for i in figures.FREQ_OMEGA_SHAPES:
        assert full.layout.shapes[i].x0 == 25.0  # the current-omega lines come first
        assert targets[("layout", "shapes", i, "x0")] == 30.0
    # the token only: a quick figure (layout.meta.filling) stays one until its fill arrives
    assert targets[("layout", "meta", "token")] == f"{sweep['token']}:{moved['token']}|n"
    full_map = liftoff_view(vehicle, point, 8.0)
    for i in figures.LIFTOFF_MARKER_TRACES:
        assert full_map.data[i].name == "current (ω, y0)"
    patch = liftoff_view(vehicle, moved, 8.0, point_only=True)
    targets = {tuple(op["location"]): op["params"]["value"] for op in patch.to_plotly_json()["operations"]}
    assert targets[("data", figures.LIFTOFF_MARKER_TRACES[0], "x")] == [30.0]
    assert targets[("data", figures.LIFTOFF_MARKER_TRACES[1], "x")] == [
        pytest.approx(3.6 * 8 * 30 / (2 * math.pi))
    ]


def test_a_store_that_went_through_json_is_recognised_as_unchanged():
    import json

    first = cb.sync_state(None, "", {}, None)
    back = json.loads(json.dumps(first["store"]).replace(".0,", ",").replace(".0}", "}"))
    assert back["vehicle"]["m"] == 420 and isinstance(back["vehicle"]["m"], int)
    widgets = dict(first["controls"])
    widgets[ids.OMEGA] = 9.0
    out = cb.sync_state(ids.OMEGA, "", widgets, back)
    assert out["subs"]["sweep"] is no_update and out["subs"]["vehicle"] is no_update
    assert out["subs"]["point"]["omega"] == 9.0


# --- the steady state: URL keys, presets, the steady start, the frequency view ---------------------------


def test_new_controls_round_trip_through_the_url_and_bad_values_are_reported():
    values, warnings = state.parse_query("?y0=0.1&start=steady&window=1&coord=phi")
    assert warnings == []
    assert values[ids.START] == "steady" and values[ids.WINDOW] is True and values[ids.BIF_COORD] == "phi"
    assert state.encode_query(values) == "?y0=0.1&window=1&start=steady&coord=phi"
    assert state.parse_query(state.encode_query(values))[0] == values
    values, warnings = state.parse_query("?start=later&coord=z&window=maybe")
    assert values[ids.START] == "rest" and values[ids.BIF_COORD] == "x" and values[ids.WINDOW] is False
    text = " ".join(warnings)
    assert "start=later" in text and "coord=z" in text and "window=maybe" in text
    # a forged widget value is an input error, not a crash
    store = state.assemble({**state.DEFAULTS, ids.START: ["steady"]})
    assert "`start` must be one of rest, steady" in store["error"]


def test_the_start_is_part_of_the_time_store_only():
    rest = state.split(_store("?y0=0.1&omega=41.5"))
    steady = state.split(_store("?y0=0.1&omega=41.5&start=steady"))
    assert rest["time"]["start"] == "rest" and steady["time"]["start"] == "steady"
    assert rest["time"]["token"] != steady["time"]["token"]
    assert all(rest[k] == steady[k] for k in ("sweep", "vehicle", "point"))  # nothing else recomputes
    assert state.restore(steady["time"], "time").start == "steady"


@pytest.mark.parametrize(("name", "omega", "view"), [
    ("fold", 25.76, "freq"), ("doubling", 41.5, "bifurcation"), ("period4", 62.3, "phase"),
    ("chaos", 70.0, "bifurcation"), ("reverse", 88.0, "freq"),
])
def test_steady_state_presets_start_on_the_orbit_at_their_place(name, omega, view):
    out = cb.sync_state({"type": ids.PRESET, "index": name}, "", {}, None)
    assert out["store"]["road"]["omega"] == omega and out["store"]["y0"] == 0.1
    assert out["store"]["start"] == "steady"
    assert presets.preset_view(name) == view and f"view={view}" in out["search"]


def test_the_preset_places_are_what_the_steady_sweep_finds():
    st = compute.steady_sweep(halfcar.TABLE1, 0.1, 0.1).result
    near = {w: int(np.argmin(np.abs(st.omega - w))) for w in (41.5, 62.3, 70.0, 88.0)}
    assert st.period[near[41.5]] == 2 and st.period[near[62.3]] == 4 and st.period[near[88.0]] == 2
    assert st.period[near[70.0]] == 0 and st.chaotic[near[70.0]]
    folds = sorted(b.omega for b in st.bifurcations if b.kind == "fold")
    assert folds[0] < 25.76 < folds[1]


def test_time_view_starts_on_the_converged_orbit():
    store = _store("?y0=0.1&omega=41.5&start=steady")
    fig, status = time_view(_sub(store, "time"))
    assert "start: on the stable period-2 orbit" in _text(status)
    assert "on the period-2 orbit" in fig.layout.title.subtitle.text
    orbit = compute.start_orbit(state.vehicle_of(store), state.road_of(store)).result
    resp = compute.time_response(state.vehicle_of(store), state.road_of(store), 5.0, "steady").result
    assert np.allclose(resp.q[0], orbit.state[:4], atol=1e-12)  # it starts on the orbit
    one = compute.orbit_run(state.vehicle_of(store), state.road_of(store)).result  # one orbit, two periods
    assert one.t[-1] == pytest.approx(2 * 2 * math.pi / 41.5)
    assert np.allclose(one.q[-1], orbit.state[:4], atol=1e-8) and np.allclose(one.q_dot[-1], orbit.state[4:],
                                                                                atol=1e-7)
    phase = phase_view(_sub(store, "time"), "wheels")
    heads = [a.text for a in phase.layout.annotations]
    assert any("one period-2 orbit" in h for h in heads) and any("on the period-2 orbit" in h for h in heads)
    # from rest as before, and it says so
    fig, status = time_view(_sub(_store("?y0=0.1&omega=41.5"), "time"))
    assert "start: from rest" in _text(status) and "from rest" in fig.layout.title.subtitle.text


def test_time_view_says_so_where_no_periodic_orbit_is_found():
    store = _store("?y0=0.1&omega=70&start=steady")
    orbit = compute.start_orbit(state.vehicle_of(store), state.road_of(store)).result
    assert orbit.period is None
    fig, status = time_view(_sub(store, "time"))
    assert "no stable periodic orbit found" in _text(status) and "settled motion" in _text(status)
    assert "from the settled motion" in fig.layout.title.subtitle.text
    resp = compute.time_response(state.vehicle_of(store), state.road_of(store), 5.0, "steady").result
    assert np.allclose(resp.q[0], orbit.state[:4])  # the settled state the search ended on
    heads = [a.text for a in phase_view(_sub(store, "time"), "body").layout.annotations]
    assert any("t ≥ 0 s" in h for h in heads)  # the whole run is settled


def test_freq_view_shows_the_steady_response_and_the_status_names_both_onsets():
    store = _store("?y0=0.1&omega=20")
    fig, status = freq_view(_sub(store, "sweep"), _sub(store, "point"))
    st = compute.steady_sweep(state.vehicle_of(store), 0.1, 0.1).result
    assert fig.layout.title.text.startswith("Steady-state frequency response")
    assert f"steady onset: ω = {st.steady_onset:.1f} rad/s" in _text(status)
    assert "first lift-off from rest" in _text(status)
    names = {tr.name for tr in fig.data}
    assert {"period-1 orbit, unstable", "steady state, period 1", "period 2", "period doubling"} <= names
    assert "paper's window measurement (peak, 2nd half of a run from rest)" not in names
    over, _ = freq_view(_sub(store, "sweep"), _sub(store, "point"), show_window=["on"])
    assert "paper's window measurement (peak, 2nd half of a run from rest)" in {tr.name for tr in over.data}
    # off screen: the status only, from the window sweep; the steady sweep is not computed for it
    other = _store("?y0=0.1&omega=20&m=430")
    fig, status = freq_view(_sub(other, "sweep"), _sub(other, "point"), draw=False)
    assert fig is no_update and "steady" not in _text(status) and "separation point S" in _text(status)


def test_a_broken_continuation_is_a_message_not_a_500(monkeypatch):
    """If the period-1 continuation breaks down (it raises RuntimeError), the view says so."""
    widgets = cb.to_widgets(presets.preset_controls("fig4"))
    store = cb.sync_state(ids.Y0, "", widgets, None)["store"]

    def broken(*_args, **_kwargs):
        raise RuntimeError("the period-1 continuation failed")

    monkeypatch.setattr(compute, "steady_sweep", broken)
    fig, status = freq_view(_sub(store, "sweep"), _sub(store, "point"))
    assert "Steady-state response not computed" in fig.layout.annotations[0].text
    assert "continuation failed" in _text(status)
    assert sweep_csv(store) is None


# --- a page load: the first screen first -------------------------------------------------------


def _loaded(query: str = "", visible: dict | None = None) -> DashSession:
    """A page opened at ``?query`` through Dash's protocol; ``visible``: what it reports on screen first."""
    from app import server

    page = DashSession(flask_transport(server.test_client()))
    page.props[(ids.URL, "search")] = query  # neither is in the layout: load() keeps them
    if visible is not None:
        page.props[(ids.VISIBLE, "data")] = visible
    page.load()
    return page


def _drawn(page: DashSession) -> set[str]:
    """The plotly views whose figure carries the token the page expects."""
    tokens = json.loads(page.props[(ids.VIEW_TOKENS, "children")])
    out = set()
    for view, graph in zip(ids.VIEWS, ids.FIGURES, strict=True):
        fig = page.props.get((graph, "figure"))
        if isinstance(fig, dict) and (fig.get("layout") or {}).get("meta", {}).get("token") == tokens[view]:
            out.add(view)
    return out


def test_a_page_load_draws_the_first_screen_only_and_the_rest_when_it_comes_into_view(tmp_path):
    compute.set_cache(ResultCache(tmp_path / "cache"))
    try:
        page = _loaded()
        assert json.loads(page.props[(ids.FIRST_DRAWN, "children")]) == ["car", "time"]
        assert _drawn(page) == {"time"}  # of the plotly views; the moving car is the other one
        state_answer = next(c.body["response"] for c in page.calls
                            if isinstance(c.body, dict) and ids.STORE in c.body.get("response", {}))
        assert ids.FIG_FREQ not in state_answer and ids.FIG_PHASE not in state_answer
        # the controls already show the URL's (default) values: none is set again, so none fires its callbacks
        assert not [k for k in cb.CONTROL_IDS if "value" in state_answer.get(k, {})]
        # the page reports the frequency response on screen, not yet drawn: it is drawn now
        page.set(ids.VISIBLE, "data", {"visible": ["freq"], "stale": ["freq"]})
        assert "freq" in _drawn(page) and "phase" not in _drawn(page)
        assert page.wait(timeout=120)  # its steady-state fill, a background job, done before the cache goes
        # a presentation-mode link to one view opens on that view alone
        shown = _loaded("?present=1&view=freq")
        assert json.loads(shown.props[(ids.FIRST_DRAWN, "children")]) == ["freq"]
        assert _drawn(shown) == {"freq"}
        # a page that reports what it shows before the state answers is drawn for that
        seen = _loaded(visible={"visible": ["liftoff"], "stale": ["liftoff"]})
        assert _drawn(seen) == {"liftoff"} and seen.props.get((ids.FIRST_DRAWN, "children")) is None
    finally:
        compute.set_cache(None)


def test_a_view_the_page_reports_drawn_gets_a_patch_for_a_new_point(tmp_path):
    """A view drawn on scroll-in was reported stale; once the page says it is drawn (the settled
    store, numbered like the report), a new current point moves its markers instead of redrawing it."""
    from dash import Patch

    compute.set_cache(ResultCache(tmp_path / "cache"))
    try:
        first = cb.sync_state(None, "?y0=0.1&omega=20", {}, None)
        widgets = dict(first["controls"])
        widgets[ids.OMEGA] = 30.0
        out = cb.sync_state(ids.OMEGA, first["search"], widgets, first["store"])
        reported = {"visible": ["freq"], "stale": ["freq"], "n": 4}
        args = (out["_values"], out["_subs"], out["_old"])
        full = cb.state_views(*args, reported)
        assert full["freq_fill"] is not no_update and not isinstance(full["freq"], Patch)
        patched = cb.state_views(*args, state.settled(reported, {"n": 4}))
        assert isinstance(patched["freq"], Patch) and patched["freq_fill"] is no_update
        # a settled report of another number, or a forged one, changes nothing
        for other in ({"n": 3}, {"n": True}, {"n": "4"}, None, [], "x"):
            assert state.settled(reported, other) == reported
        assert state.settled({"visible": ["freq"], "stale": ["freq"], "n": True}, {"n": True})["stale"]
    finally:
        compute.set_cache(None)
