"""The road selector and the ride view without a browser: state, URL, figure, table, CSV, cache.

The numbers the view shows are checked against independent oracles: the
drive over the selector's bump against ``solve_ivp`` on the same
piecewise-linear road (tests/reference.py), with the metrics computed from
the oracle's states by the formulas written out here and the ISO 2631-1
weighting applied in the time domain (scipy's bilinear transform of the
standard's analogue filter), not by the package's FFT weighting.
"""

from __future__ import annotations

import io
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.signal
from reference import reference_road, rhs_factory

import halfcar
from halfcar.analysis.ride import METRICS, acceleration_spectra, ride_metrics, ride_report
from halfcar.analysis.weighting import WEIGHTINGS
from halfcar.cache import ResultCache
from halfcar.figures.theme import THEMES
from halfcar.ui import callbacks, compute, ids, state
from halfcar.ui.roads import DRIVE_LIMIT, LAG_STEP, RideRoad, restore_road, snap_lag
from halfcar.ui.views.freq import freq_view
from halfcar.ui.views.ride import metric_rows, ride_csv, ride_view
from halfcar.ui.views.time import time_view

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True, scope="module")
def private_cache(tmp_path_factory):
    compute.set_cache(ResultCache(tmp_path_factory.mktemp("ride-cache")))
    yield
    compute.set_cache(None)


def _subs(query: str) -> dict:
    values, warnings = state.parse_query(query)
    assert not warnings, warnings
    return state.split(state.assemble(values))


# --- the sine road: as before ----------------------------------------------------------------------

#: The ``time`` sub-store tokens of main before the road selector (commit 055f135): unchanged inputs.
TIME_TOKENS_BEFORE = {"": "c1e8d5f713a9", "?y0=0.1&omega=20": "e9490ea1818f",
                      "?y0=0.05&omega=15&start=steady&unequal=1&y02=0.07": "62f75107147b"}


@pytest.mark.parametrize("query", sorted(TIME_TOKENS_BEFORE))
def test_the_sine_road_through_the_selector_is_the_time_response_as_before(query):
    subs = _subs(query + ("&" if query else "?") + "road=sine")
    assert subs["time"]["token"] == TIME_TOKENS_BEFORE[query]  # the time response's inputs are unchanged
    assert subs["time"]["road"]["phase"] == 0.0
    r = state.restore(subs["ride"], "ride")
    assert r.ride.kind == "sine" and r.ride.harmonic == state.restore(subs["time"], "time").road
    # the ride view draws the time response's own run: one cache entry for both views
    time_view(subs["time"])
    got = compute.ride_run(r.vehicle, r.ride)
    assert got.hit
    t = state.restore(subs["time"], "time")
    direct = (halfcar.simulate(t.vehicle, t.road, t_end=t.t_end, samples=2001) if t.start == "rest" else
              compute.time_response(t.vehicle, t.road, t.t_end, t.start).result)
    np.testing.assert_array_equal(got.result.q, direct.q)
    events = [(e.t, e.wheel, e.kind) for e in direct.events]
    assert [(e.t, e.wheel, e.kind) for e in got.result.events] == events


def test_the_phase_lag_reaches_the_time_response_and_the_sweep():
    subs = _subs("?y0=0.05&lag=3.141592654")
    assert subs["time"]["road"]["phase"] == math.pi  # snapped: the URL's 10 digits are a hair above pi
    r = state.restore(subs["sweep"], "sweep")
    assert r.phase == math.pi
    freq_view(subs["sweep"], subs["point"])
    st = compute.steady_sweep(r.vehicle, 0.05, 0.05, math.pi).result
    assert compute.steady_sweep(r.vehicle, 0.05, 0.05, math.pi).hit  # the view computed this one
    # pure roll input on a nearly symmetric car: the body hardly bounces, it rolls
    assert st.linear[:, 0].max() < 0.2 * compute.steady_sweep(r.vehicle, 0.05, 0.05).result.linear[:, 0].max()
    run = halfcar.simulate(r.vehicle, halfcar.Road(0.05, 0.05, 8.0, math.pi), t_end=5.0, samples=2001)
    np.testing.assert_array_equal(compute.time_response(r.vehicle, state.restore(subs["time"], "time").road,
                                                        5.0).result.q, run.q)
    assert "right lags by 3.14 rad" in time_view(subs["time"])[0].layout.title.text.replace("<br>", " ")


def test_the_lag_snaps_to_the_slider_steps():
    assert snap_lag(4e-16) == 0.0
    assert snap_lag(-3.141592654) == -math.pi
    assert snap_lag(18 * LAG_STEP + 3e-10) == 18 * LAG_STEP == pytest.approx(math.pi / 2)
    assert snap_lag(0.1) == 0.1  # off the grid: kept


# --- URL -------------------------------------------------------------------------------------------

ROUND_TRIPS = [
    "?road=iso",
    "?lag=1.570796327&road=iso&speed=60&class=E&length=300&seed=5&tracks=independent&rattle=0.05",
    "?road=bump&speed=30&bump_len=1.5&bump_h=0.12&bump_wheels=right",
    "?road=pothole&hole_len=0.3&hole_d=0.08&hole_wheels=both",
    "?y0=0.1&omega=20&lag=-0.7853981634",
]


@pytest.mark.parametrize("query", ROUND_TRIPS)
def test_the_url_round_trip_of_the_road(query):
    values, warnings = state.parse_query(query)
    assert not warnings
    assert state.encode_query(values) == query
    again, _ = state.parse_query(state.encode_query(values))
    assert again == values
    widgets = callbacks.to_widgets(values)
    assert all(k in widgets for k in ids.ROAD_CONTROLS)


@pytest.mark.parametrize(("query", "match"), [
    ("?road=moon", "`road=moon` must be one of sine, iso, bump, pothole; using sine"),
    ("?class=Z", "`class=Z` must be one of A, B, C, D, E, F, G, H; using C"),
    ("?tracks=parallel", "`tracks=parallel` must be one of identical, independent, correlated"),
    ("?speed=fast", "`speed=fast` is not a number; using 80"),
    ("?speed=400", "`speed=400` is outside [5, 250] [km/h]; using 80"),
    ("?length=0", "`length=0` is outside [10, 1000] [m]"),
    ("?seed=1.5", "`seed=1.5` must be a whole number"),
    ("?seed=nan", "`seed=nan` must be a whole number"),
    ("?lag=inf", "`lag=inf` is outside"),
    ("?rattle=0", "`rattle=0` is outside (0, 0.5] [m]"),
    ("?bump_h=-0.1", "`bump_h=-0.1` is outside [0, 0.2] [m]"),
    ("?hole_wheels=middle", "`hole_wheels=middle` must be one of both, left, right; using left"),
])
def test_bad_road_values_in_the_url_are_reported_and_replaced(query, match):
    values, warnings = state.parse_query(query)
    assert any(match in w for w in warnings), warnings
    key = query[1:].split("=")[0]
    assert values[key] == state.DEFAULTS[key]
    store = state.assemble(values)
    assert store["error"] is None and state.ride_error_of(store) is None


def test_only_the_selected_roads_inputs_are_in_its_store():
    bump = _subs("?road=bump")["ride"]
    assert bump["road"] == {"kind": "bump", "speed": 80.0, "length": 0.5, "height": 0.05, "wheels": "both"}
    assert _subs("?road=bump&seed=9")["ride"]["token"] == bump["token"]  # an ISO input: nothing to redo
    assert _subs("?road=bump&bump_h=0.06")["ride"]["token"] != bump["token"]
    assert _subs("?road=iso&lag=1")["ride"]["token"] == _subs("?road=iso")["ride"]["token"]


def test_a_road_too_long_to_drive_is_the_ride_views_error_only():
    values, _ = state.parse_query("?road=iso&speed=5&length=1000")
    store = state.assemble(values)
    assert store["error"] is None
    assert f"over the dashboard's limit of {DRIVE_LIMIT:g} s" in state.ride_error_of(store)
    subs = state.split(store)
    assert subs["time"]["error"] is None and subs["ride"]["error"]
    state.restore(store, "store")  # the downloads of the other views still work
    fig, _ = ride_view(subs["ride"])
    assert "over the dashboard's limit" in fig.layout.annotations[0].text.replace("<br>", " ")
    assert fig.layout.meta["token"] == subs["ride"]["token"] + "|n"
    out = callbacks.sync_state(None, "?road=iso&speed=5&length=1000", {}, None)
    assert "Road of the ride view" in str(out["message"])


def test_restore_road_refuses_forgeries():
    good = _subs("?road=iso")["ride"]["road"]
    assert restore_road(good) == RideRoad("iso", speed=80.0, road_class="C", length=200.0, seed=0,
                                          tracks="correlated")
    for forged, match in [({**good, "extra": 1}, "exactly the fields"), ({**good, "seed": True}, "`seed`"),
                          ({**good, "class": ["C"]}, "`class`"), ({**good, "speed": math.nan}, "`speed`"),
                          ({"kind": "sine"}, "exactly the fields"), ("iso", "`road` must be an object")]:
        with pytest.raises(ValueError, match=match):
            restore_road(forged)


# --- against the oracle: the selector's bump, with lift-off ------------------------------------------

def _oracle_metrics(vehicle, profile, speed, t):
    """Metrics of the drive over ``profile`` from solve_ivp's states, by the formulas written out here."""
    v = speed / 3.6
    # the same piecewise-linear road with its collinear knots dropped (the oracle restarts at each knot)
    knots = np.flatnonzero(np.abs(np.diff(np.column_stack([profile.left, profile.right]), 2, axis=0)).sum(1)
                           > 1e-15) + 1
    keep = np.unique(np.r_[0, knots, profile.distance.size - 1])
    tk = profile.distance[keep] / v
    ref = reference_road(vehicle, tk, profile.left[keep], profile.right[keep], float(t[-1]), t.size, t_eval=t)
    y = ref.y
    road = np.column_stack([np.interp(t, tk, profile.left[keep]), np.interp(t, tk, profile.right[keep])])
    air = np.zeros((t.size, 2), bool)
    flights = [[], []]
    for wheel in (0, 1):
        since = None
        for te, w, kind in ref.events:
            if w != wheel + 1:
                continue
            if kind == "lift-off":
                since = te
            else:
                flights[wheel].append((since, te))
                air[(t > since) & (t < te), wheel] = True
                since = None
    b = vehicle.b1 + vehicle.b2
    v_ = vehicle
    W = np.array([(v_.m1 + v_.b2 / b * v_.m) * v_.g, (v_.m2 + v_.b1 / b * v_.m) * v_.g])  # static tyre loads
    force = np.where(air, 0.0, W - v_.kt * (y[:, 2:4] - road))
    x, phi, x1, x2 = y[:, :4].T
    travel = np.column_stack([x - x1 + v_.b1 * phi, x - x2 - v_.b2 * phi])

    def road_at(s):
        return np.interp(s, tk, profile.left[keep]), np.interp(s, tk, profile.right[keep])

    def at(i):
        rhs, _ = rhs_factory(vehicle, 0, 0, 1, tuple(air[i]), road_at)
        return rhs(t[i], y[i])[4:6]

    acc = np.array([at(i) for i in range(t.size)])
    fs = 1.0 / (t[1] - t[0])
    aw = np.column_stack([_time_domain_weighting(acc[:, 0], fs, "Wk"),
                          _time_domain_weighting(acc[:, 1], fs, "We")])
    duration = float(t[-1])
    return {
        "rms_body_acc": np.sqrt(np.mean(acc[:, 0] ** 2)), "rms_roll_acc": np.sqrt(np.mean(acc[:, 1] ** 2)),
        "weighted_rms_body_acc": np.sqrt(np.mean(aw[:, 0] ** 2)),
        "weighted_rms_roll_acc": np.sqrt(np.mean(aw[:, 1] ** 2)),
        "vdv_body": (np.sum(aw[:, 0] ** 4) / fs) ** 0.25,
        "dlc": force.std(axis=0) / W, "min_tyre_force": force.min(axis=0),
        "airborne_fraction": np.array([sum(b - a for a, b in fl) / duration for fl in flights]),
        "longest_airborne": np.array([max((b - a for a, b in fl), default=0.0) for fl in flights]),
        "max_travel": np.abs(travel).max(axis=0), "rms_travel": np.sqrt(np.mean(travel**2, axis=0)),
        "travel_exceeded": (np.abs(travel) > 0.05).mean(axis=0), "events": ref.events, "force": force,
    }


def _time_domain_weighting(signal, fs, name):
    """ISO 2631-1's analogue weighting as polynomials in s, through scipy's bilinear transform, in time."""
    w = WEIGHTINGS[name]
    w1, w2, w3, w4 = (2 * np.pi * f for f in (w.f1, w.f2, w.f3, w.f4))
    q1 = 1 / np.sqrt(2)
    num = np.polymul([1, 0, 0], [w2**2])
    den = np.polymul([1, w1 / q1, w1**2], [1, w2 / q1, w2**2])
    num = np.polymul(num, [1 / w3, 1])
    den = np.polymul(den, [1 / w4**2, 1 / (w.q4 * w4), 1])
    if math.isfinite(w.f5):
        w5, w6 = 2 * np.pi * w.f5, 2 * np.pi * w.f6
        num = np.polymul(num, np.array([1 / w5**2, 1 / (w.q5 * w5), 1]) * (w5 / w6) ** 2)
        den = np.polymul(den, [1 / w6**2, 1 / (w.q6 * w6), 1])
    bz, az = scipy.signal.bilinear(num, den, fs)
    return scipy.signal.lfilter(bz, az, signal)


@pytest.fixture(scope="module")
def bump_case():
    subs = _subs("?road=bump&bump_h=0.1&speed=60&rattle=0.05")
    r = state.restore(subs["ride"], "ride")
    resp = compute.ride_run(r.vehicle, r.ride).result
    oracle = _oracle_metrics(r.vehicle, r.ride.profile(r.vehicle.b), r.ride.speed, resp.t)
    return subs, r, resp, oracle


def test_the_drive_of_the_view_matches_the_oracle(bump_case):
    _, _, resp, oracle = bump_case
    assert resp.n_events >= 4  # both wheels leave the road and land
    assert [(e.wheel, e.kind) for e in resp.events] == [(w, k) for _, w, k in oracle["events"]]
    assert max(abs(e.t - te) for e, (te, _, _) in zip(resp.events, oracle["events"], strict=True)) <= 1e-9


def test_the_metrics_the_view_shows_are_the_oracles(bump_case):
    subs, _, resp, oracle = bump_case
    fig, extra = ride_view(subs["ride"], 0.05)
    table = extra[-1]
    body = table.children[1].children
    shown = {row.to_plotly_json()["props"]["data-metric"]: [c.children for c in row.children[1:-2]]
             for row in body}
    assert list(shown) == list(METRICS)
    m = ride_report(resp, rattle_space=0.05).metrics
    for name, _label, values, _unit, _definition in metric_rows(m):
        assert shown[name] == values, name
    exact = ("rms_body_acc", "rms_roll_acc", "dlc", "min_tyre_force", "max_travel", "rms_travel",
             "airborne_fraction", "longest_airborne", "travel_exceeded")
    for name in exact:  # the solver is exact: these agree to the oracle's own accuracy
        np.testing.assert_allclose(getattr(m, name), oracle[name], rtol=1e-6, atol=1e-6, err_msg=name)
    for name in ("weighted_rms_body_acc", "weighted_rms_roll_acc", "vdv_body"):  # FFT vs bilinear IIR
        np.testing.assert_allclose(getattr(m, name), oracle[name], rtol=0.03, err_msg=name)
    assert np.all(m.min_tyre_force == 0) and np.all(m.airborne_fraction > 0)
    # the figure: the tyre-force traces keep their peaks, the planes' titles carry the same numbers
    f1 = next(d for d in fig.data if d.name == "tyre force F1")
    assert float(np.max(f1.y)) == pytest.approx(oracle["force"][:, 0].max(), rel=1e-6)
    notes = " ".join(a.text for a in fig.layout.annotations)
    assert f"DLC {oracle['dlc'][0]:.3f}" in notes
    assert f"in the air {oracle['airborne_fraction'][1]:.1%}" in notes
    assert f"a_w = {oracle['weighted_rms_body_acc']:.3g} m/s² (Wk)" in notes
    # shaded while in the air: one box per located flight
    shade = [d for d in fig.data if d.name == "in the air"]
    flights = len([e for e in resp.events if e.wheel == 1]) // 2
    assert len(shade) == 2 and list(shade[0].x).count(None) == flights


def test_the_spectra_integrate_to_the_mean_squares():
    """Parseval: the area under each PSD is its signal's mean square (the Hann window costs little)."""
    road = halfcar.iso8608_profile("C", 1000.0, 0.05, seed=2, tracks="correlated")
    resp = halfcar.drive(halfcar.TABLE1, road, 80.0)
    s = acceleration_spectra(resp)
    m = ride_metrics(resp)
    for psd, rms in ((s.body, m.rms_body_acc), (s.body_weighted, m.weighted_rms_body_acc),
                     (s.roll, m.rms_roll_acc), (s.roll_weighted, m.weighted_rms_roll_acc)):
        assert np.sqrt(np.trapezoid(psd, s.frequency)) == pytest.approx(rms, rel=0.03)
    assert s.resolution == pytest.approx(0.125, rel=0.01)
    rep = ride_report(resp)
    assert rep.metrics.as_dict() == m.as_dict()


def test_the_spectra_leave_scipy_signal_out_of_the_start_up():
    """welch_psd imports scipy.signal when a spectrum is asked for, not when halfcar or the app loads."""
    code = "import sys, app; print('scipy.signal' in sys.modules)"
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "False"


# --- the figure: line language, themes -------------------------------------------------------------

@pytest.mark.parametrize("key", sorted(THEMES))
def test_the_ride_figure_follows_the_line_language_and_the_theme(key):
    subs = _subs("?road=pothole&hole_d=0.08&hole_wheels=both")
    mode = {"present": THEMES[key].present, "narrow": THEMES[key].narrow}
    fig, _ = ride_view(subs["ride"], None, mode)
    theme = THEMES[key]
    assert fig.layout.meta["token"] == subs["ride"]["token"] + f"|{key}"
    assert fig.layout.font.size == theme.font and fig.layout.uirevision == "ride"
    dashes = {d.name: (d.line.dash or "solid") for d in fig.data if d.type == "scatter" and d.mode == "lines"
              and d.name != "in the air"}
    for name, dash in dashes.items():
        if name.startswith(("tyre force", "F1", "F2", "d1", "d2", "Wk", "We")):
            assert dash == "solid", name
        elif name.startswith(("static", "W1", "W2", "rattle")):
            assert dash == "dashdot", name
        else:
            assert name == "unweighted" and dash == "dot", name
    widths = {d.line.width for d in fig.data if d.name in ("tyre force F1", "F1")}
    assert widths == {theme.line}
    # every axis one unit; the roll spectrum in degrees
    titles = [fig.layout[f"yaxis{n}"].title.text for n in ("", 2, 3, 4, 5)]
    assert titles == ["F1 [N]", "F2 [N]", "d1, d2 [m]", "x'' PSD [(m/s²)²/Hz]", "φ'' PSD [(°/s²)²/Hz]"]
    legends = {d.legend for d in fig.data}
    assert legends == {"legend", "legend2", "legend3", "legend4", "legend5"}  # one per plane


def test_the_rattle_space_is_drawn_or_named_off_scale():
    subs = _subs("?road=bump&bump_h=0.02")
    near, _ = ride_view(subs["ride"], 0.01)
    assert [d.y[0] for d in near.data if d.name == "rattle space ±r"] == [0.01, -0.01]
    far, extra = ride_view(subs["ride"], 0.4)
    assert not [d for d in far.data if d.name == "rattle space ±r"]
    assert "±0.4 m (off scale)" in " ".join(a.text for a in far.layout.annotations)
    bad, extra = ride_view(subs["ride"], "abc")
    assert "The rattle space must be" in str(extra[0].children)
    assert "±0.08 m (off scale)" in " ".join(a.text for a in bad.layout.annotations)  # the default


# --- the CSV -------------------------------------------------------------------------------------------

def test_the_ride_csv_has_the_header_block_and_every_sample():
    subs = _subs("?road=pothole&speed=50")
    out = ride_csv(subs["ride"], 0.06)
    text = out["content"]
    assert out["filename"] == f"halfcar_ride_pothole_{subs['ride']['token']}.csv"
    head = [x[2:] for x in text.splitlines() if x.startswith("#")]
    assert head[0] == f"halfcar {halfcar.__version__}"
    assert "m = 420.0 [kg]" in head and "b1/b = 0.48275862068965514 [-]" in head
    road = next(x for x in head if x.startswith("road: "))
    assert road.startswith("road: half-cosine pothole 0.05 m over 0.5 m under left wheel(s), ")
    assert "speed: 50.0 km/h" in head and "rattle space: 0.06 m" in head
    data = np.genfromtxt(io.StringIO(text), delimiter=",", names=True, skip_header=len(head))
    r = state.restore(subs["ride"], "ride")
    rep = ride_report(compute.ride_run(r.vehicle, r.ride).result, rattle_space=0.06)
    np.testing.assert_array_equal(data["t"], rep.t)
    np.testing.assert_array_equal(data["F1"], rep.tyre_force[:, 0])
    np.testing.assert_array_equal(data["x_ddot_wk"], rep.weighted[:, 0])
    metrics = {x.split(" = ")[0][7:]: x.split(" = ")[1] for x in head if x.startswith("metric ")}
    assert set(metrics) == set(METRICS)
    assert metrics["rms_body_acc"] == f"{rep.metrics.rms_body_acc!r} [m/s²]"
    assert ride_csv({"vehicle": 1}, 0.06) is None  # forged: nothing


def test_the_sine_csv_names_the_harmonic_road():
    subs = _subs("?y0=0.1&omega=20&lag=0.5235987756")
    head = [x for x in ride_csv(subs["ride"])["content"].splitlines() if x.startswith("#")]
    assert (f"# road: harmonic, y01 = 0.1 m, y02 = 0.1 m, omega = 20.0 rad/s, phase (right behind left) = "
            f"{math.pi / 6!r} rad") in head
    assert "# run: 5 s, from rest" in head


def test_the_state_answer_draws_the_ride_view_when_its_road_changes():
    first = callbacks.sync_state(None, "?road=iso", {}, None)
    widgets = dict(first["controls"])
    widgets[ids.SEED] = 4
    out = callbacks.sync_state(ids.SEED, "?road=iso", widgets, first["store"])
    assert set(k for k, v in out["subs"].items() if v is not callbacks.no_update) == {"ride"}
    on_screen = {"visible": ["ride"], "stale": []}
    drawn = callbacks.state_views(out["_values"], out["_subs"], out["_old"], on_screen)
    assert drawn["ride"] is not callbacks.no_update and drawn["time"] is callbacks.no_update
    assert "seed 4" in drawn["ride"].layout.title.text
    assert out["search"] == "?road=iso&seed=4"
