"""The design-study figure builders (Figs. 7, 10-15 and the amplitude study) against the study results."""

from __future__ import annotations

import math

import numpy as np
import pytest

import halfcar as h
from halfcar import figures
from halfcar.studies import ROLL_INDEX, amplitude_study, anti_roll_study, mass_centre_study, roll_time_series

GRID = h.frequency_grid(1.0, 100.0, 120)


@pytest.fixture(scope="module")
def p_study():
    return mass_centre_study(h.TABLE1, (0.30, 0.40, 0.50), 0.1, GRID)


@pytest.fixture(scope="module")
def kr_study():
    return anti_roll_study(h.TABLE1, (25000.0, 1000.0), 0.1, GRID)


def _unit(title: str) -> bool:
    return "[" in title and "]" in title


def test_peak_roll_figure_has_one_trace_with_and_one_without_separation(p_study):
    fig = figures.peak_roll_figure(p_study)
    assert len(fig.data) == 2
    sep, lin = fig.data
    assert "with separation" in sep.name and "without separation" in lin.name
    np.testing.assert_allclose(sep.x, [0.30, 0.40, 0.50])
    np.testing.assert_allclose(sep.y, np.degrees(p_study.peaks(ROLL_INDEX, True)))  # degrees on the axis
    np.testing.assert_allclose(sep.customdata, p_study.peaks(ROLL_INDEX, True))  # radians in the hover
    np.testing.assert_allclose(lin.y, np.degrees(p_study.peaks(ROLL_INDEX, False)))
    assert sep.line.dash == "dash" and lin.line.dash is None  # one line language everywhere
    # the roll peak grows as the mass centre leaves the middle (p = 0.5: no roll on an equal road)
    assert sep.y[0] > sep.y[1] > 100 * sep.y[2]
    x_title = fig.layout.xaxis.title.text
    assert x_title.startswith("mass-centre ratio p") and "[-]" in x_title
    assert "[°]" in fig.layout.yaxis.title.text


def test_danger_zone_shapes_match_the_study(kr_study):
    # [rad]: kR = 1000 exceeds it (0.048 rad near 26 rad/s), kR = 25000 too (roll resonance)
    threshold = 0.01
    zones = kr_study.danger_zones(threshold)
    assert sum(len(z) for z in zones) >= 2
    fig = figures.roll_study_figure(kr_study, zones, threshold)
    drawn = [s for s in fig.layout.shapes if (s.name or "").startswith("danger zone")]
    expected = [(lo, hi) for z in zones for lo, hi in z]
    np.testing.assert_allclose([(s.x0, s.x1) for s in drawn], expected)
    for s, (i, _) in zip(drawn, [(i, b) for i, z in enumerate(zones) for b in z], strict=True):
        label = f"kR = {kr_study.values[i]:.6g} N m/rad"
        assert label in s.name
    # the threshold line sits at the threshold, in degrees like the axis
    lines = [s for s in fig.layout.shapes if s.type == "line"]
    assert any(s.y0 == pytest.approx(math.degrees(threshold)) == s.y1 for s in lines)
    # one curve with separation (dashed) and one linear (solid) per value, the curves are the study's
    assert len(fig.data) == 2 * len(kr_study.values)
    np.testing.assert_allclose(fig.data[2].y, np.degrees(kr_study.curves(ROLL_INDEX, True)[1]), rtol=1e-6)
    assert fig.data[2].line.dash == "dash" and fig.data[3].line.dash is None
    assert "[rad/s]" in fig.layout.xaxis.title.text and "[°]" in fig.layout.yaxis.title.text


def test_no_danger_zone_says_so(kr_study):
    threshold = math.radians(7.0)  # roll never reaches 7 degrees here (docs/paper-reproduction.md row 20)
    zones = kr_study.danger_zones(threshold)
    assert all(len(z) == 0 for z in zones)
    fig = figures.roll_study_figure(kr_study, zones, threshold)
    assert not [s for s in fig.layout.shapes if (s.name or "").startswith("danger zone")]
    sub = fig.layout.title.subtitle.text
    assert "no danger zone" in sub and "off scale" in sub


def test_panel_figure_fig12_and_fig10():
    sw = h.sweep(h.TABLE1, 0.1, omega=GRID)
    zones = [[20.0, 25.0], [60.0, 62.0]]
    fig = figures.frequency_response_panel_figure(sw, h.TABLE1, 1, rollover_deg=(7.0, 10.0),
                                                  danger_zones=zones)
    drawn = [(s.x0, s.x1) for s in fig.layout.shapes if (s.name or "").startswith("danger zone")]
    assert drawn == [(20.0, 25.0), (60.0, 62.0)]
    np.testing.assert_allclose(fig.data[1].y, sw.separation[:, 1] / 0.1, rtol=1e-6)
    assert fig.layout.yaxis.title.text == "φ/y0 [rad/m]"
    fig10 = figures.frequency_response_panel_figure(sw, h.TABLE1, 2)
    hl = [s for s in fig10.layout.shapes if s.type == "line" and s.y0 == s.y1]
    assert [s.y0 for s in hl] == pytest.approx([h.TABLE1.x_T1 / 0.1])
    with pytest.raises(ValueError, match="`coordinate`"):
        figures.frequency_response_panel_figure(sw, h.TABLE1, 4)


def test_linear_response_figure_fig7():
    lin = h.linear_response(h.TABLE1, GRID, 0.1, 0.1)
    fig = figures.linear_response_figure(lin)
    assert len(fig.data) == 4
    np.testing.assert_allclose(fig.data[0].y, lin.amplitude[:, 0] / 0.1, rtol=1e-6)
    assert fig.data[1].yaxis == "y2" and "[rad/m]" in fig.layout.yaxis2.title.text
    assert "[-]" in fig.layout.yaxis.title.text and "[rad/s]" in fig.layout.xaxis.title.text


def test_roll_time_series_figure_fig14():
    resps = roll_time_series(h.TABLE1, (0.35, 0.5), h.Road.equal(0.1, 20.0), 2.0, 401)
    fig = figures.roll_time_series_figure(resps)
    rolls = [t for t in fig.data if t.name and t.name.startswith("p = ")]
    assert [t.name for t in rolls] == ["p = 0.35", "p = 0.5"]
    # one scale for all planes: the p = 0.5 plane is flat on the p = 0.35 plane's scale
    assert tuple(fig.layout.yaxis.range) == tuple(fig.layout.yaxis2.range)
    assert fig.layout.yaxis.range[1] == pytest.approx(1.1 * np.abs(resps[0].q[:, 1]).max(), rel=1e-6)
    assert "[s]" in fig.layout.xaxis2.title.text and "[rad]" in fig.layout.yaxis2.title.text


def test_amplitude_study_figure():
    st = amplitude_study(h.TABLE1, (0.02, 0.1), GRID)
    fig = figures.amplitude_study_figure(st)
    s_lines = [s for s in fig.layout.shapes if s.type == "line"]
    expected = [s for s in st.separation_points() if s is not None] * 2  # both panels
    assert sorted(s.x0 for s in s_lines) == pytest.approx(sorted(expected))
    assert "[-]" in fig.layout.yaxis.title.text and "[°/m]" in fig.layout.yaxis2.title.text
    linear = [tr for tr in fig.data if tr.name.startswith("linear")]
    assert linear and all(tr.line.dash is None for tr in linear)
    assert all(tr.line.dash == "dash" for tr in fig.data if "with separation" in tr.name)
