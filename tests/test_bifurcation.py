"""The brute-force bifurcation diagram and the (omega, y0) periodicity map."""

import math

import numpy as np
import pytest

from halfcar import TABLE1, Road, bifurcation_diagram, periodicity_map, simulate

Y0 = 0.1


@pytest.fixture(scope="module")
def diagram():
    return bifurcation_diagram(TABLE1, Y0, omega=[20.0, 45.0, 70.0, 82.5, 97.0], settle=300, samples=64)


def test_each_band_gets_its_period(diagram):
    assert diagram.directions == ("up", "down")
    expected = [1, 2, 0, 4, 1]
    for d in range(2):
        assert list(diagram.period[d]) == expected
    assert diagram.chaotic[0, 2] and diagram.lyapunov[0, 2] > 0.5
    periodic = diagram.period > 0
    assert np.all(diagram.lyapunov[periodic] < 0)
    assert not diagram.chaotic[periodic].any()


def test_poincare_samples_are_the_motion_at_multiples_of_the_period(diagram):
    """The samples are the time response at t = kT, and at period 2 they alternate."""
    i = 1
    road = Road.equal(Y0, float(diagram.omega[i]))
    samples = diagram.samples[0, i]
    resp = simulate(TABLE1, road, 4 * road.period, 5, initial=np.r_[samples[0, :4], samples[0, 4:]])
    assert resp.n_events > 0
    np.testing.assert_allclose(np.column_stack([resp.q, resp.q_dot]), samples[:5], rtol=0, atol=1e-10)
    assert np.abs(samples[1] - samples[0]).max() > 1e-3


def test_up_and_down_sweeps_show_coexisting_attractors():
    """Hysteresis: where the two sweeps disagree, both attractors exist (brute force keeps each)."""
    res = bifurcation_diagram(TABLE1, Y0, omega=np.linspace(62.0, 67.0, 41), settle=200, samples=64)
    up, down = res.period
    differ = np.flatnonzero((up != down) & (up > 0) & (down > 0))
    assert differ.size > 3
    i = int(differ[len(differ) // 2])
    road = Road.equal(Y0, float(res.omega[i]))
    for d, n in ((0, up[i]), (1, down[i])):
        start = res.samples[d, i, -1]
        resp = simulate(TABLE1, road, 2000 * road.period, 2001, initial=start)
        strobe = np.column_stack([resp.q, resp.q_dot])[-40:]
        assert np.abs(strobe[n:] - strobe[:-n]).max() < 1e-8  # still period n after 2000 periods


def test_cli_shapes(diagram):
    cols = diagram.columns()
    rows = 2 * 5 * 64
    assert all(len(v) == rows for v in cols.values())
    assert list(cols) == ["omega", "direction", "sample", "x", "phi", "x1", "x2"]
    points = diagram.points()
    assert len(points) == 10
    chaotic = [p for p in points if p["period"] is None]
    assert all(p["lyapunov"] > 0 for p in chaotic)
    assert all(p["lyapunov"] is None for p in points if p["period"] is not None)


def test_progress_and_cancel():
    seen = []
    res = bifurcation_diagram(TABLE1, Y0, omega=np.linspace(20, 30, 6), settle=10, samples=8,
                              direction="up", progress=lambda done, total: seen.append((done, total)))
    assert res is not None and seen[-1] == (6, 6)
    assert bifurcation_diagram(TABLE1, Y0, omega=np.linspace(20, 30, 6), settle=10, samples=8,
                               progress=lambda done, total: done < 3) is None


def test_periodicity_map():
    res = periodicity_map(TABLE1, [10.0, 45.0, 70.0], [0.01, 0.1], settle=300, samples=64)
    assert res.period.shape == (2, 3)
    assert list(res.period[0]) == [1, 1, 1]
    assert not res.lifts_off[0, 0]
    assert list(res.period[1]) == [1, 2, 0]
    assert list(res.lifts_off[1]) == [False, True, True]  # the steady onset is at 16.6 rad/s
    assert res.chaotic[1, 2]


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"settle": -1}, "`settle`"),
    ({"samples": 2}, "`samples`"),
    ({"direction": "sideways"}, "`direction`"),
    ({"omega": [0.0, 10.0]}, "`omega`"),
])
def test_bad_arguments(kwargs, match):
    args = {"omega": [10.0, 20.0], **kwargs}
    with pytest.raises(ValueError, match=match):
        bifurcation_diagram(TABLE1, Y0, **args)


def test_chaos_next_to_a_coexisting_stable_orbit_is_called_chaos():
    """Table 1, y0 = 0.1 m, swept down to 74 rad/s: the motion is chaotic there, but a stable
    period-4 orbit coexists (the partner of an unstable period-2 orbit, far from the motion) and was
    reported as the attractor.  The oracle from the diagram's own sample neither repeats nor stays
    close to a neighbour started 1e-9 away."""
    from reference import reference

    from halfcar.analysis.orbits import repetition_defects

    d = bifurcation_diagram(TABLE1, 0.1, omega=[74.0, 80.0, 88.0, 95.0], direction="down")
    assert d.period[0, 0] == 0 and d.chaotic[0, 0] and d.lyapunov[0, 0] > 0.3
    assert d.period[0, 1] == 4  # the period-4 attractor at 80 rad/s, where the sweep came from
    w, n = 74.0, 160
    T = 2 * math.pi / w
    z = d.samples[0, 0, -1]
    ref = reference(TABLE1, 0.1, 0.1, w, n * T, n + 1, y_init=z)
    assert np.min(repetition_defects(ref.y[-65:], 16)) > 0.05  # no period up to 16 after 160 periods
    near = reference(TABLE1, 0.1, 0.1, w, 40 * T, 41, y_init=z + 1e-9 * np.abs(z).max() * np.eye(8)[0])
    gap = np.abs(near.y[:, :4] - ref.y[:41, :4]).max(axis=1)
    assert math.log(gap[-1] / gap[1]) / (39 * T) > 0.3  # neighbours separate: a positive exponent
