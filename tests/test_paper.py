"""The paper's numbers that the model, as the paper writes it, reproduces.

Quy et al. (2025), Table 1 vehicle.  Tolerances follow the paper's own
precision ("approximately 0.01 m", "approximately 6 rad/s").
"""

import numpy as np
import pytest

from halfcar import TABLE1, Road, linear_response, resonances, simulate, sweep, vehicle_speed


def _steady_amplitudes(road, t_end=5.0):
    resp = simulate(TABLE1, road, t_end, 5001)
    return resp, np.abs(resp.q[resp.t >= t_end / 2]).max(axis=0)


def test_fig2_in_contact_amplitudes():
    """y0 = 0.01 m, omega = 8 rad/s: wheels ~0.010 m, body ~0.015 m, no lift-off, roll negligible."""
    resp, amp = _steady_amplitudes(Road.equal(0.01, 8.0))
    assert resp.n_events == 0
    assert amp[2] == pytest.approx(0.010, rel=0.1) and amp[3] == pytest.approx(0.010, rel=0.1)
    assert amp[0] == pytest.approx(0.015, rel=0.1)
    assert amp[1] < 0.1 * amp[0]  # roll [rad] vs bounce [m]: "extremely small"


def test_fig3_unequal_road():
    """y02 = 0.02 m: left wheel ~0.01 m, right ~0.02 m, roll reaches ~0.005 rad, still in contact."""
    resp, amp = _steady_amplitudes(Road(0.01, 0.02, 8.0))
    assert resp.n_events == 0
    assert amp[2] == pytest.approx(0.01, rel=0.1)
    assert amp[3] == pytest.approx(0.02, rel=0.1)
    assert amp[1] == pytest.approx(0.005, rel=0.2)


def test_fig4_both_wheels_separate():
    """y0 = 0.1 m, omega = 20 rad/s: both indicators switch on (eqs. 11-12)."""
    resp = simulate(TABLE1, Road.equal(0.1, 20.0), 5.0, 2001)
    assert resp.lift_offs(1) > 0 and resp.lift_offs(2) > 0
    assert resp.indicators[:, 0].max() == 0.05 and resp.indicators[:, 1].min() == -0.05


def test_fig7_resonances_and_ratios():
    """Two resonances, ~6 and ~60 rad/s; body peak ~2 y0, wheels ~3 y0."""
    res = resonances(TABLE1)
    assert res.body_peaks[0] == pytest.approx(6.0, rel=0.1)
    assert res.body_peaks[1] == pytest.approx(60.0, rel=0.1)
    assert res.body_peak_ratio[0] == pytest.approx(2.0, rel=0.05)
    w = np.linspace(1.0, 100.0, 4000)
    ratio = linear_response(TABLE1, w).amplitude
    assert ratio[:, 2].max() == pytest.approx(3.0, rel=0.1)
    assert w[np.argmax(ratio[:, 2])] == pytest.approx(60.0, rel=0.1)


def test_eq13_speeds_of_fig8():
    """T = 8 m at 6 rad/s ~ 28 km/h; T = 2 m at 60 rad/s ~ 69 km/h (point B)."""
    assert vehicle_speed(6.0, 8.0) == pytest.approx(28.0, abs=0.6)
    assert vehicle_speed(60.0, 2.0) == pytest.approx(69.0, abs=0.6)


def test_fig9_separation_changes_the_response():
    """Below the separation point both curves agree; above it the body response is far larger."""
    res = sweep(TABLE1, 0.1)
    s = res.separation_omega
    assert s is not None and 5.0 < s < 25.0
    before = res.omega < s
    np.testing.assert_allclose(res.separation[before][:, [0, 2, 3]], res.linear[before][:, [0, 2, 3]],
                               rtol=2e-3)
    after = res.omega > 30.0
    assert np.median(res.separation[after, 0] / res.linear[after, 0]) > 3.0
