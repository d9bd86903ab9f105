"""The view registry: every key of ids.VIEWS is a module with its View, and the page is built from them."""

from __future__ import annotations

import json

import pytest
from dash import no_update

from halfcar.cache import ResultCache
from halfcar.ui import callbacks, compute, ids, state, views
from halfcar.ui.layout import build_layout
from halfcar.ui.views.bifurcation import bif_view
from halfcar.ui.views.car import car_view
from halfcar.ui.views.compare import compare_view
from halfcar.ui.views.freq import freq_view
from halfcar.ui.views.liftoff import liftoff_view
from halfcar.ui.views.periodicity import pmap_view
from halfcar.ui.views.phase import phase_view
from halfcar.ui.views.ride import ride_view
from halfcar.ui.views.speed import speed_view
from halfcar.ui.views.time import time_view


@pytest.fixture(autouse=True, scope="module")
def private_cache(tmp_path_factory):
    compute.set_cache(ResultCache(tmp_path_factory.mktemp("cache")))
    yield
    compute.set_cache(None)


def _walk(component):
    """Every component of a dash component tree."""
    yield component
    children = getattr(component, "children", None)
    for child in children if isinstance(children, list | tuple) else [children]:
        if hasattr(child, "to_plotly_json"):
            yield from _walk(child)


def test_every_registered_key_is_a_module_with_its_view():
    assert tuple(v.key for v in views.VIEWS) == ids.VIEWS
    assert tuple(v.figure_id for v in views.VIEWS) == ids.FIGURES
    assert ids.FIGURES == (ids.FIG_TIME, ids.CAR_ANIMATION, ids.FIG_PHASE, ids.FIG_RIDE, ids.FIG_FREQ,
                           ids.FIG_BIF, ids.FIG_SPEED, ids.FIG_LIFTOFF, ids.FIG_PMAP, ids.COMPARE_TABLE)
    for v in views.VIEWS:
        assert v.label and set(v.stores) <= set(state.SUBSTORES)


def test_no_two_views_write_the_same_output():
    names = [name for v in views.VIEWS for name in v.outputs]
    targets = [out for v in views.VIEWS for out in v.outputs.values()]
    assert len(set(names)) == len(names) == len(views.STATE_OUTPUTS)
    assert len(set(targets)) == len(targets)


def test_the_page_has_a_card_a_graph_and_a_selector_entry_per_view():
    page = list(_walk(build_layout()))
    ids_on_page = [getattr(c, "id", None) for c in page]
    for v in views.VIEWS:
        assert {"type": ids.CARD, "index": v.key} in ids_on_page
        assert v.figure_id in ids_on_page
        assert v.caption.startswith("What you see"), v.key  # every view explains itself
        for component_id, _prop in v.outputs.values():
            assert component_id in ids_on_page
    selector = next(c for c in page if getattr(c, "id", None) == ids.VIEW)
    assert [o["value"] for o in selector.options] == list(ids.VIEWS)
    assert all(o["label"] for o in selector.options)
    figs = next(c for c in page if getattr(c, "id", None) == ids.VIEW_FIGURES)
    assert json.loads(figs.children) == views.figure_ids()
    assert list(json.loads(figs.children)) == list(ids.VIEWS)  # display order, for assets/visibility.js


def test_each_view_carries_the_token_its_registry_entry_expects():
    store = state.assemble(state.parse_query("?y0=0.1&omega=20")[0])
    subs = state.split(store)
    expected = views.view_tokens(subs)
    assert all(t.endswith("|n") for t in expected.values())  # the desktop theme's key
    assert views.view_tokens(subs, "p")["time"] == expected["time"][:-2] + "|p"
    car = car_view(subs["time"])
    assert car["token"] == expected["car"] and car["n"] > 0 and car["svg"].startswith("<svg")
    drawn = {
        "time": time_view(subs["time"])[0],
        "phase": phase_view(subs["time"]),
        "ride": ride_view(subs["ride"])[0],
        "freq": freq_view(subs["sweep"], subs["point"])[0],
        "bifurcation": bif_view(subs["sweep"], subs["point"])[0],
        "speed": speed_view(subs["vehicle"], 1.2)[0],
        "liftoff": liftoff_view(subs["vehicle"], subs["point"], 8.0),
        "periodicity": pmap_view(subs["vehicle"], subs["point"])[0],
    }
    assert compare_view(subs["time"], subs["sweep"], None)[1] == expected["compare"]  # a table, not a figure
    assert set(drawn) | {"car", "compare"} == set(ids.VIEWS)
    for key, fig in drawn.items():
        assert fig.layout.meta["token"] == expected[key], key


def test_the_state_answer_draws_only_the_views_whose_stores_changed():
    first = callbacks.sync_state(None, "?y0=0.05", {}, None)
    widgets = dict(first["controls"])
    widgets[ids.THRESHOLD] = 0.9  # a view-only control: no sub-store changes
    out = callbacks.sync_state(ids.THRESHOLD, "?y0=0.05", widgets, first["store"])
    drawn = callbacks.state_views(out["_values"], out["_subs"], out["_old"], None)
    assert set(drawn) == set(views.STATE_OUTPUTS) and all(v is no_update for v in drawn.values())
    widgets[ids.KR] = 1000.0  # the vehicle: every sub-store but the point
    out = callbacks.sync_state(ids.KR, "?y0=0.05", widgets, first["store"])
    on_screen = {"visible": ["speed"], "stale": []}
    drawn = callbacks.state_views(out["_values"], out["_subs"], out["_old"], on_screen)
    assert drawn["speed"] is not no_update and drawn["bands"] is not no_update
    assert drawn["status_time"] is not no_update and drawn["status_sweep"] is not no_update  # always current
    off_screen = ("time", "car", "phase", "freq", "bifurcation", "liftoff", "compare")
    assert all(drawn[k] is no_update for k in off_screen)
    assert drawn["bif_request"] is no_update  # no job for a view off screen


def _speed_subs(query):
    return state.split(state.assemble(state.parse_query(query)[0]))


def test_speed_view_draws_the_light_wheel_hop_peak_its_band_and_the_bands_to_a_tenth():
    """c = 20 N s/m, threshold 1.8: the 63 rad/s peak (x/y0 = 1.90) is narrower than the 400-point grid;
    the curve reaches it (the paper's equations solved at a dense scan), its band is drawn wide enough
    to see, and the table's speeds have the decimals to tell its ends apart."""
    import numpy as np
    from test_analysis import _body_ratio_oracle

    from halfcar import VehicleParams

    subs = _speed_subs("?c=20&thr=1.8")
    fig, table = speed_view(subs["vehicle"], 1.8)
    body = fig["data"][0]
    assert body["name"].startswith("body x/y0")
    x, y = np.asarray(body["x"], float), np.asarray(body["y"], float)
    near = (x > 62.5) & (x < 63.5)
    scan = np.linspace(62.9, 63.05, 30001)
    top = _body_ratio_oracle(VehicleParams(c=20.0))(scan).max()
    assert y[near].max() == pytest.approx(top, rel=1e-6) and top > 1.8
    rects = [s for s in fig["layout"]["shapes"] if s["type"] == "rect" and s["xref"] == "x"]
    assert len(rects) == 2 and min(r["x1"] - r["x0"] for r in rects) >= 0.004 * x.max() * (1 - 1e-12)
    text = json.dumps(table, default=str, ensure_ascii=False)
    assert "62.9\u201363.0" in text and "36.0\u201336.1" in text  # rad/s; km/h at T = 1 m


def test_speed_view_names_a_threshold_far_above_the_response_and_an_empty_box():
    subs = _speed_subs("?y0=0.1")
    fig, _ = speed_view(subs["vehicle"], 3.0)  # above Table 1's peak of 1.94: the plot reaches up to it
    assert fig["layout"]["yaxis"]["range"][1] > 3.0
    fig, _ = speed_view(subs["vehicle"], 50.0)
    assert any("far above the response" in a["text"] for a in fig["layout"]["annotations"])
    _, table = speed_view(subs["vehicle"], None)  # what the browser sends for a refused entry
    assert "the box is empty, or its entry is not one" in json.dumps(table, default=str, ensure_ascii=False)
