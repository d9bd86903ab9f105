"""Plain figures (the dashboard's requests) are the very JSON a validated go.Figure gives.

The server builds figure specs without plotly's validation
(:func:`halfcar.figures.theme.plain_figures`, registered per request by
:mod:`halfcar.ui.plain`); every view's answer, in every display mode, must
serialise exactly as the validated figure does -- typed arrays, template and
all -- so that the browser draws the same thing.
"""

from __future__ import annotations

import json
import re

import numpy as np
import plotly.graph_objects as go
import pytest
from dash import no_update
from dash._utils import to_json

import halfcar
from halfcar.cache import ResultCache
from halfcar.figures import bifurcation as bif_figures
from halfcar.figures.theme import NORMAL, PRESENTATION_COMPACT, PlainFigure, plain_figures
from halfcar.ui import callbacks, compute, ids, views
from halfcar.ui.views.freq import freq_fill

QUERIES = ["?y0=0.1&omega=20", "?y0=0.01&omega=8&window=1", "?y0=0.05&omega=30&unequal=1&y02=0.08&phase=body",
           "?y0=0.08&omega=12&start=steady&m=430", "?y0=0.1&omega=20&present=1", "?y0=abc"]


@pytest.fixture(autouse=True, scope="module")
def private_cache(tmp_path_factory):
    compute.set_cache(ResultCache(tmp_path_factory.mktemp("cache")))
    yield
    compute.set_cache(None)


def _answer(query: str, plain: bool, narrow: bool = False) -> dict:
    with plain_figures(plain):
        out = callbacks.sync_state(None, query, {}, None, {"narrow": narrow})
        return callbacks.state_views(out["_values"], out["_subs"], {}, None, out["_mode"], True)


def _json(value) -> object:
    return json.loads(to_json(value))


def _timeless(value) -> object:
    """The JSON of a status line without its compute times and cache notes (they differ run to run),
    or of a request without its time stamp."""
    text = re.sub(r"\d+(\.\d+)? (ms|s)\b", "T", to_json(value))
    text = re.sub(r'"at": ?[\d.e+-]+', '"at": 0', text)
    return json.loads(re.sub(r"cache (hit|miss, computed)", "C", text))


@pytest.mark.parametrize("narrow", [False, True])
@pytest.mark.parametrize("query", QUERIES)
def test_every_view_answers_the_same_json_plain_or_validated(query, narrow):
    validated, plain = _answer(query, False, narrow), _answer(query, True, narrow)
    assert set(plain) == set(validated)
    figures = 0
    for key in plain:
        if isinstance(validated[key], go.Figure):
            assert isinstance(plain[key], PlainFigure), key
            figures += 1
            assert _json(plain[key]) == _json(validated[key]), key
        else:
            assert _timeless(plain[key]) == _timeless(validated[key]), key
    assert figures >= 5


@pytest.mark.parametrize("narrow", [False, True])
@pytest.mark.parametrize("query", QUERIES)
def test_the_frequency_views_fill_is_the_same_json_plain_or_validated(query, narrow):
    """The steady state that follows a quick answer (views/freq.py's second step) is sent plain too."""
    out = callbacks.sync_state(None, query, {}, None, {"narrow": narrow})
    sweep, point = out["_subs"]["sweep"], out["_subs"]["point"]
    window = out["_values"][ids.WINDOW]
    request = {"token": views.view_tokens(out["_subs"], out["_mode"]["key"])["freq"], "window": window}
    filled = {}
    for plain in (False, True):
        with plain_figures(plain):
            filled[plain] = freq_fill(request, sweep, point, out["_mode"], window)
    if out["store"]["error"]:  # an invalid input: the state callback's message, nothing to fill
        assert filled[True] is no_update and filled[False] is no_update
        return
    assert isinstance(filled[True]["figure"], PlainFigure) and isinstance(filled[False]["figure"], go.Figure)
    assert _json(filled[True]["figure"]) == _json(filled[False]["figure"])
    assert _timeless(filled[True]["status"]) == _timeless(filled[False]["status"])


def test_a_plain_figure_reads_like_a_go_figure():
    resp = halfcar.simulate(halfcar.TABLE1, halfcar.Road.equal(0.1, 20.0), 2.0, 801)
    with plain_figures():
        plain = halfcar.figures.time_response_figure(resp, NORMAL, max_points=300)
    fig = halfcar.figures.time_response_figure(resp, NORMAL, max_points=300)
    assert plain.layout.title.text == fig.layout.title.text
    assert plain.layout.title.subtitle.text == fig.layout.title.subtitle.text
    assert plain.layout.yaxis.range == fig.layout.yaxis.range
    assert plain.layout.nothing_set is None and fig.layout.meta is None
    assert [t.name for t in plain.data] == [t.name for t in fig.data]
    for a, b in zip(plain.data, fig.data, strict=True):
        if b.y is not None:
            np.testing.assert_array_equal(a.y, b.y)
    plain.layout.meta = {"token": "t"}
    assert plain["layout"]["meta"] == {"token": "t"} and plain.layout.meta["token"] == "t"
    assert _json(plain.to_figure()) == _json(plain)


def test_outside_a_request_builders_still_validate():
    with plain_figures():
        pass
    assert isinstance(halfcar.figures.theme.message_figure("x"), go.Figure)


def test_the_bifurcation_and_study_figures_are_the_same_json_plain_or_validated():
    diagram = halfcar.bifurcation_diagram(halfcar.TABLE1, 0.1, omega=np.linspace(15, 25, 6), settle=20,
                                          samples=16)
    for theme in (NORMAL, PRESENTATION_COMPACT):
        with plain_figures():
            plain = bif_figures.bifurcation_figure(diagram, 0, 20.0, theme)
        assert _json(plain) == _json(bif_figures.bifurcation_figure(diagram, 0, 20.0, theme))
