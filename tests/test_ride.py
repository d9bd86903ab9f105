"""Ride and road-holding metrics: the ISO 2631-1 weightings against the standard's tables,
and the metrics on a random road against the analytic random-vibration integral.
"""

import numpy as np
import pytest

from halfcar import TABLE1, linear_response
from halfcar.analysis.ride import ride_metrics, suspension_travel, tyre_forces
from halfcar.analysis.weighting import vdv, weighted, weighting_response
from halfcar.drive import drive
from halfcar.roads import bump_profile, iso8608_profile, iso8608_psd, isotropic_coherence
from halfcar.solver import DrivenProfile

# ISO 8041-1:2017 Annex B design-goal weighting factors (Tables B.4, B.3, B.8): band n, centre 10^(n/10) Hz.
STANDARD = {
    "Wk": {-10: 0.03121, -6: 0.1832, -3: 0.4188, 0: 0.4825, 3: 0.5308, 5: 0.8071, 7: 1.039, 8: 1.054,
           10: 0.9884, 12: 0.7743, 15: 0.4031, 18: 0.1857, 20: 0.08873, 22: 0.02922},
    "We": {-10: 0.06252, -5: 0.5394, -2: 0.9389, 0: 0.8798, 2: 0.6372, 5: 0.3218, 9: 0.1263, 12: 0.06314,
           16: 0.02481, 20: 0.007071},
    "Wd": {-8: 0.1553, -2: 0.9443, 0: 1.011, 4: 0.7733, 10: 0.2017, 16: 0.04965, 20: 0.01414},
}


@pytest.mark.parametrize("name", sorted(STANDARD))
def test_weightings_match_the_standards_tables(name):
    for n, factor in STANDARD[name].items():
        assert abs(weighting_response(name, 10 ** (n / 10))) == pytest.approx(factor, rel=0.02)


def test_weighting_a_sine_scales_it_by_the_factor():
    fs, f0 = 1000.0, 6.31
    t = np.arange(0, 60, 1 / fs)
    aw = weighted(np.sin(2 * np.pi * f0 * t), fs, "Wk")
    middle = aw[(t > 10) & (t < 50)]
    assert np.sqrt(2 * np.mean(middle**2)) == pytest.approx(abs(weighting_response("Wk", f0)), rel=1e-3)
    # VDV of a unit-amplitude steady sine over T: (3 T / 8)^(1/4)
    assert vdv(np.sin(2 * np.pi * f0 * t), fs) == pytest.approx((3 * 60 / 8) ** 0.25, rel=1e-3)


def _iso_filter(name):
    """The ISO 2631-1 Annex A analogue filter of ``name`` as polynomials in s (numerator, denominator)."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = {"Wk": (0.4, 100, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
                                          "We": (0.4, 100, 1.0, 1.0, 0.63, None, None, None, None)}[name]
    w1, w2, w3, w4 = (2 * np.pi * f for f in (f1, f2, f3, f4))
    q1 = 1 / np.sqrt(2)
    num = np.polymul([1, 0, 0], [w2**2])
    den = np.polymul([1, w1 / q1, w1**2], [1, w2 / q1, w2**2])
    num = np.polymul(num, [1 / w3, 1])
    den = np.polymul(den, [1 / w4**2, 1 / (q4 * w4), 1])
    if f5 is not None:
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        num = np.polymul(num, np.array([1 / w5**2, 1 / (q5 * w5), 1]) * (w5 / w6) ** 2)
        den = np.polymul(den, [1 / w6**2, 1 / (q6 * w6), 1])
    return num, den


@pytest.mark.parametrize("name", ["Wk", "We"])
@pytest.mark.parametrize("seconds", [0.5, 2.0, 30.0])
def test_weighting_is_the_filter_run_from_rest_on_a_record_of_any_length(name, seconds):
    """Against scipy's time-domain simulation of the standard's analogue filter: a short record
    used to wrap the filter's 0.4 Hz tail around (10 % on the roll RMS of a 0.5 s record)."""
    from scipy.signal import lsim

    fs = 4000.0
    t = np.arange(0.0, seconds, 1 / fs)
    ramp = np.sin(0.5 * np.pi * np.minimum(t / 0.25, 1.0)) ** 2  # a smooth start: no step for lsim to resolve
    a = ramp * (np.sin(2 * np.pi * 3.0 * t) + 0.5 * np.sin(2 * np.pi * 9.0 * t + 1.0) + 0.3)
    _, ref, _ = lsim(_iso_filter(name), a, t)
    got = weighted(a, fs, name)
    assert np.abs(got - ref).max() <= 2e-4 * np.abs(ref).max()
    assert np.sqrt(np.mean(got**2)) == pytest.approx(np.sqrt(np.mean(ref**2)), rel=5e-5)


def test_metrics_refuse_a_record_too_coarse_for_the_weightings():
    from halfcar import Road, simulate

    resp = simulate(TABLE1, Road.equal(0.05, 60.0), t_end=100.0)  # 2001 samples: 20 Hz
    with pytest.raises(ValueError, match=r"250 Hz or more, got 20 Hz.*samples >= 25001"):
        ride_metrics(resp)
    fine = simulate(TABLE1, Road.equal(0.05, 60.0), t_end=100.0, samples=25001)
    assert ride_metrics(fine, t_from=10.0).weighted_rms_roll_acc > 0


def _analytic(vehicle, road_class, speed, length, dx, tracks):
    """RMS body and roll acceleration, tyre-force DLC (left) and travel (left): integral of |H|^2 PSD.

    The road in time at ``speed`` has the one-sided PSD ``Gd(f / v) / v``; the two
    tracks have the coherence ``gamma`` (1 identical, 0 independent, isotropic model).
    """
    v = speed / 3.6
    f = np.geomspace(1e-3, 250.0, 60000)
    om = 2 * np.pi * f
    n = f / v
    G = np.where((n >= 1 / length) & (n <= 1 / (2 * dx)), iso8608_psd(road_class, n) / v, 0.0)
    gamma = {"identical": np.ones_like(n), "independent": np.zeros_like(n),
             "correlated": isotropic_coherence(n, vehicle.b)}[tracks]
    hl = linear_response(vehicle, om, 1.0, 0.0).X
    hr = linear_response(vehicle, om, 0.0, 1.0).X

    def rms(a, b):
        return np.sqrt(np.trapezoid(G * (abs(a) ** 2 + abs(b) ** 2 + 2 * gamma * np.real(a * np.conj(b))), f))

    acc_l, acc_r = -(om**2)[:, None] * hl, -(om**2)[:, None] * hr
    tyre_l, tyre_r = -vehicle.kt * (hl[:, 2] - 1.0), -vehicle.kt * hr[:, 2]
    d_l = hl[:, 0] - hl[:, 2] + vehicle.b1 * hl[:, 1]
    d_r = hr[:, 0] - hr[:, 2] + vehicle.b1 * hr[:, 1]
    return np.array([rms(acc_l[:, 0], acc_r[:, 0]), rms(acc_l[:, 1], acc_r[:, 1]),
                     rms(tyre_l, tyre_r) / vehicle.static_loads[0], rms(d_l, d_r)])


@pytest.mark.parametrize("tracks", ["identical", "correlated", "independent"])
def test_random_road_metrics_match_the_random_vibration_integral(tracks):
    """No lift-off on a class B road at 60 km/h: the time-domain metrics are the linear ones, within 5 %.

    With independent tracks the travel is dominated by the longest waves (few
    harmonics, a random sample), so only the accelerations and the tyre force
    are compared there.
    """
    length, dx, speed = 2000.0, 0.05, 60.0
    sims = []
    for seed in range(3):
        resp = drive(TABLE1, iso8608_profile("B", length, dx, seed=seed, tracks=tracks), speed)
        assert resp.n_events == 0
        m = ride_metrics(resp, t_from=5.0)
        sims.append([m.rms_body_acc, m.rms_roll_acc, m.dlc[0], m.rms_travel[0]])
    ratio = np.mean(sims, axis=0) / _analytic(TABLE1, "B", speed, length, dx, tracks)
    compared = ratio if tracks != "independent" else ratio[:3]
    assert np.all(np.abs(compared - 1) <= 0.05), ratio


def test_lift_off_on_a_bump_shows_in_the_metrics():
    resp = drive(TABLE1, bump_profile(0.5, 0.1, dx=0.01, lead_in=2.0, lead_out=5.0), 40.0)
    m = ride_metrics(resp, rattle_space=0.05)
    assert resp.n_events > 0
    assert np.all(m.min_tyre_force == 0.0) and np.all(m.airborne_fraction > 0)
    assert np.all(m.longest_airborne > 0) and np.all(m.longest_airborne < resp.t[-1])
    assert np.all(m.max_travel > 0.05) and np.all(m.travel_exceeded > 0)
    forces = tyre_forces(resp)
    assert np.all(forces[resp.airborne] == 0)
    assert np.allclose(forces[0], TABLE1.static_loads)  # static at the start
    assert np.allclose(suspension_travel(resp)[0], 0.0)
    d = m.as_dict()
    assert set(d) >= {"rms_body_acc", "weighted_rms_body_acc", "vdv_body", "dlc", "min_tyre_force"}


def test_metrics_need_equal_sampling():
    resp = drive(TABLE1, bump_profile(), 20.0, sample_rate=333.0)  # the last interval is shorter
    assert not np.isclose(resp.t[-1] - resp.t[-2], resp.t[1] - resp.t[0])
    with pytest.raises(ValueError, match="equal intervals"):
        ride_metrics(resp)


@pytest.mark.parametrize("length", [0.1, 0.11, 0.37])
def test_any_bump_length_drives_to_equally_spaced_samples_and_metrics(length):
    """A bump whose ends fall between road samples makes an unevenly sampled road; the drive's
    samples are still equally spaced to its end (the metrics need that), and the bump is whole."""
    profile = bump_profile(length, 0.05, 0.01)
    assert profile.left.max() == 0.05  # its top is a sample
    assert np.diff(profile.distance).min() > 0.4 * 0.01  # no sliver segment next to an end
    resp = drive(TABLE1, profile, 80.0)
    steps = np.diff(resp.t)
    assert resp.t[-1] == pytest.approx(DrivenProfile(profile, 80.0).duration, rel=1e-12)
    assert np.abs(steps - steps.mean()).max() <= 1e-9 * steps.mean()
    metrics = ride_metrics(resp)
    assert 0.0 < metrics.as_dict()["rms_body_acc"] < 10.0


def test_a_drive_cut_short_by_t_end_is_still_equally_sampled():
    """drive(t_end=5 s) on a 0.05 m road at 80 km/h: 5 s is not a whole number of 0.00225 s samples;
    the samples are spaced evenly to t_end (the last one was 0.0005 s short), so the metrics run."""
    profile = iso8608_profile("C", 200.0, 0.05, 1)
    resp = drive(TABLE1, profile, 80.0, t_end=5.0)
    steps = np.diff(resp.t)
    assert resp.t[-1] == 5.0 and np.abs(steps - steps.mean()).max() <= 1e-9 * steps.mean()
    assert 1.0 / steps.mean() >= 250.0
    whole = drive(TABLE1, profile, 80.0)  # the whole road keeps its rate: a whole number per road sample
    assert (0.05 / (80.0 / 3.6)) / np.diff(whole.t).mean() == pytest.approx(round((0.05 / (80 / 3.6)) /
                                                                                  np.diff(whole.t).mean()))
    assert ride_metrics(resp).as_dict()["rms_body_acc"] > 0
