"""Our side of every row of docs/paper-reproduction.md (Quy et al. 2025, section 3).

Rows marked *reproduced* assert the paper's claim at the paper's own
precision; rows marked *differs* assert the number the table states for our
model, so that the table cannot go stale silently.  Independent facts
(eigenvalues, the exact linear FRF, eq. 13 by hand) are used where they
exist; the separating responses come from the exact solver on the table's
grid: 1-100 rad/s, 400 points, ``t_end = max(6 s, 20 periods)``, peak over
the second half, start from rest unless stated.
"""

import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.optimize

from halfcar import (
    TABLE1,
    Road,
    VehicleParams,
    liftoff_onset,
    linear_response,
    matrices,
    natural_frequencies,
    resonances,
    simulate,
    sweep,
    vehicle_speed,
)
from halfcar.studies import anti_roll_study, mass_centre_study

Y0 = 0.1
ROLLOVER_7DEG = math.radians(7.0)


@pytest.fixture(scope="module")
def rest():
    return sweep(TABLE1, Y0)


@pytest.fixture(scope="module")
def steady():
    return sweep(TABLE1, Y0, initial="steady")


@pytest.fixture(scope="module")
def anti_roll():
    return anti_roll_study(TABLE1, (25000.0, 1000.0), y0=Y0)


@pytest.fixture(scope="module")
def mass_centre():
    return mass_centre_study(TABLE1, y0=Y0)


def _onset_root(vehicle, wheel=None):
    """Frequency at which the linear steady-state onset amplitude equals Y0."""
    def f(w):
        onset = liftoff_onset(vehicle, [w])
        return (onset.y0_onset[0] if wheel is None else onset.per_wheel[0, wheel]) - Y0
    return scipy.optimize.brentq(f, 5.0, 30.0, xtol=1e-10)


def _first_departure(result, coordinate, rtol):
    sep, lin = result.separation[:, coordinate], result.linear[:, coordinate]
    rel = np.abs(sep - lin) / lin
    return float(result.omega[np.flatnonzero(rel > rtol)[0]])


# --- Table 1, static compressions, natural frequencies ---------------------------------

def test_table1_values():
    assert (TABLE1.m, TABLE1.Ix, TABLE1.m1, TABLE1.m2) == (420.0, 820.0, 53.0, 53.0)
    assert (TABLE1.b1, TABLE1.b2, TABLE1.k, TABLE1.kt, TABLE1.c, TABLE1.kR) == (
        0.7, 0.75, 10000.0, 200000.0, 1000.0, 25000.0)


def test_static_compressions_eqs_7_10():
    b = 0.7 + 0.75
    x_T1 = (53 + 420 * 0.75 / b) * 9.81 / 200000
    x_T2 = (53 + 420 * 0.7 / b) * 9.81 / 200000
    assert TABLE1.static_compressions == pytest.approx((x_T1, x_T2), rel=1e-12)
    assert TABLE1.static_compressions == pytest.approx((0.013255, 0.012545), abs=1e-6)


def test_natural_frequencies():
    assert natural_frequencies(TABLE1) == pytest.approx([6.517, 6.750, 62.951, 62.965], abs=1e-3)


# --- Fig. 7 -----------------------------------------------------------------------------

def test_fig7_resonances_near_6_and_60():
    res = resonances(TABLE1)
    assert res.body_peaks == pytest.approx([6.273, 58.954], abs=1e-3)
    assert res.body_peaks == pytest.approx([6.0, 60.0], rel=0.06)


def test_fig7_body_twice_wheels_three_times_y0():
    res = resonances(TABLE1)
    assert res.body_peak_ratio[0] == pytest.approx(1.936, abs=1e-3)
    w = np.linspace(1.0, 100.0, 20000)
    amp = linear_response(TABLE1, w).amplitude
    for i in (2, 3):
        assert amp[:, i].max() == pytest.approx(3.19, abs=0.005)
        assert w[np.argmax(amp[:, i])] == pytest.approx(60.78, abs=0.05)


def test_fig7_roll_shape_differs_from_wheels():
    """Differs: roll is dominated by its ~6.6 rad/s peak, the wheels by their ~60.8 rad/s peak."""
    w = np.linspace(1.0, 100.0, 20000)
    amp = linear_response(TABLE1, w).amplitude
    roll, wheel = amp[:, 1], amp[:, 2]
    low, high = w < 15.0, w > 30.0
    assert w[low][np.argmax(roll[low])] == pytest.approx(6.58, abs=0.02)
    assert roll[low].max() == pytest.approx(0.1392, abs=1e-4)
    assert roll[high].max() == pytest.approx(0.00337, abs=1e-5)
    assert roll[low].max() / roll[high].max() > 40
    assert wheel[low].max() == pytest.approx(1.070, abs=1e-3)
    assert wheel[high].max() / wheel[low].max() > 2.9


# --- Figs. 2-4: time responses ---------------------------------------------------------

def test_fig2_amplitudes_and_negligible_roll():
    lin = linear_response(TABLE1, [8.0], 0.01, 0.01).amplitude[0]
    assert lin == pytest.approx([0.01528, 0.000547, 0.01038, 0.01042], abs=2e-5)
    resp = simulate(TABLE1, Road.equal(0.01, 8.0), 5.0, 5001)
    assert resp.n_events == 0
    amp = np.abs(resp.q[resp.t >= 2.5]).max(axis=0)
    assert amp[[0, 2, 3]] == pytest.approx([0.015, 0.010, 0.010], rel=0.06)
    assert amp[1] == pytest.approx(0.00070, abs=1e-5)  # roll mode transient still in the window
    assert amp[1] < math.radians(0.05)


def test_fig3_unequal_road():
    lin = linear_response(TABLE1, [8.0], 0.01, 0.02).amplitude[0]
    assert lin[[2, 3]] == pytest.approx([0.01, 0.02], rel=0.08)
    assert lin[1] == pytest.approx(0.005, rel=0.05)
    resp = simulate(TABLE1, Road(0.01, 0.02, 8.0), 5.0, 5001)
    assert resp.n_events == 0
    assert np.abs(resp.q[:, 1]).max() == pytest.approx(0.00684, abs=2e-5)


def test_fig4_both_wheels_separate():
    resp = simulate(TABLE1, Road.equal(0.1, 20.0), 5.0, 2001)
    assert resp.lift_offs(1) == 16 and resp.lift_offs(2) == 16
    assert resp.airborne_fraction(1, 2.5) == pytest.approx(0.266, abs=0.005)
    assert resp.airborne_fraction(2, 2.5) == pytest.approx(0.341, abs=0.005)
    assert resp.indicators[:, 0].max() == 0.05 and resp.indicators[:, 1].min() == -0.05


def test_steady_state_within_0_3_s_differs():
    """Differs: the slowest (roll) mode decays at 0.585 1/s; even the wheel hop leaves 6 % after 0.3 s."""
    mats = matrices(TABLE1)
    a = np.block([[np.zeros((4, 4)), np.eye(4)],
                  [-np.linalg.solve(mats.M, mats.K), -np.linalg.solve(mats.M, mats.C)]])
    rates = np.unique(np.round(-np.linalg.eigvals(a).real, 6))
    assert rates == pytest.approx([0.5852, 2.2004, 9.4915, 9.6135], abs=1e-4)
    assert math.exp(-rates.min() * 3.0) == pytest.approx(0.173, abs=0.001)
    assert math.log(100) / rates.min() == pytest.approx(7.87, abs=0.01)
    assert math.exp(-rates.max() * 0.3) > 0.05


# --- Fig. 9-11: the separation point and the separated response ------------------------

def test_fig9_separation_point(rest):
    assert rest.separation_omega == pytest.approx(12.662, abs=1e-3)  # first lift-off, transient from rest
    assert _onset_root(TABLE1) == pytest.approx(16.630, abs=1e-3)  # steady state, right wheel first
    assert liftoff_onset(TABLE1, [16.63]).first_wheel[0] == 2
    assert _onset_root(TABLE1, wheel=0) == pytest.approx(17.606, abs=1e-3)
    for i in (0, 2, 3):  # where the curves visibly part (5 %): "around 20 rad/s"
        assert _first_departure(rest, i, 0.05) == pytest.approx(20.0, abs=0.7)


def test_fig9_same_point_for_all_coordinates(steady):
    assert steady.separation_omega == pytest.approx(16.632, abs=1e-3)
    departures = [_first_departure(steady, i, 1e-6) for i in range(4)]
    assert max(departures) - min(departures) <= 0.25  # one grid step (0.248 rad/s)


def test_fig9_low_frequency_consistency(rest, steady):
    below = rest.omega < rest.separation_omega
    rel = np.abs(rest.separation[below] - rest.linear[below]) / rest.linear[below]
    assert rel[:, [0, 2, 3]].max() < 2e-4
    assert rel[:, 1].max() == pytest.approx(0.100, abs=0.003)  # roll transient residue
    below = steady.omega < steady.separation_omega
    np.testing.assert_allclose(steady.separation[below], steady.linear[below], rtol=1e-9)


def test_fig10_static_compression_line():
    w = np.linspace(1.0, 100.0, 100000)
    lin = linear_response(TABLE1, w)
    line = TABLE1.x_T1 / Y0
    assert line == pytest.approx(0.1326, abs=1e-4)
    assert lin.amplitude[:, 2].min() == pytest.approx(0.588, abs=0.001)  # x1/y0 never meets the line
    crossing = w[np.flatnonzero(np.abs(lin.tyre[:, 0]) > line)[0]]
    assert crossing == pytest.approx(17.606, abs=0.002)  # tyre deflection meets it at the left onset


def test_fig11_body_six_to_ten_times(rest):
    after = rest.omega > rest.separation_omega
    ratio = rest.separation[after, 0] / rest.linear[after, 0]
    assert np.median(ratio) == pytest.approx(5.97, abs=0.05)
    assert np.mean(ratio > 10) == pytest.approx(0.264, abs=0.01)
    assert ratio.max() == pytest.approx(23.0, abs=0.1)
    assert rest.omega[after][np.argmax(ratio)] == pytest.approx(100.0)
    above20 = rest.separation[rest.omega > 20, 0] / rest.linear[rest.omega > 20, 0]
    assert np.median(above20) == pytest.approx(6.37, abs=0.05)


def test_conclusion_five_times(rest):
    after = rest.omega > rest.separation_omega
    ratio = rest.separation[after] / rest.linear[after]
    assert np.mean(ratio[:, 0] > 5) == pytest.approx(0.773, abs=0.01)
    assert np.median(ratio[:, 1]) == pytest.approx(7.36, abs=0.05)
    assert np.median(ratio[:, 2]) == pytest.approx(1.055, abs=0.01)
    assert np.median(ratio[:, 3]) == pytest.approx(1.039, abs=0.01)


# --- Figs. 12-13: roll and the anti-roll bar -------------------------------------------

def test_fig12_roll_ratio_and_danger_zone(anti_roll):
    s = anti_roll.sweeps[0]
    assert s.separation[:, 1].max() / Y0 == pytest.approx(0.136, abs=0.001)
    assert s.omega[np.argmax(s.separation[:, 1])] == pytest.approx(6.71, abs=0.01)
    dz = (s.omega >= 83) & (s.omega <= 94)
    assert s.separation[dz, 1].max() == pytest.approx(0.0032, abs=5e-5)
    hi = s.omega > 40
    assert s.separation[hi, 1].max() == pytest.approx(0.0053, abs=5e-5)
    assert anti_roll.danger_zones(ROLLOVER_7DEG)[0].size == 0


def test_fig13_low_anti_roll(anti_roll):
    assert anti_roll.separation_points() == pytest.approx([12.662, 12.662], abs=1e-3)
    soft = VehicleParams(kR=1000.0)
    assert natural_frequencies(soft) == pytest.approx([3.663, 6.734, 62.951, 62.965], abs=1e-3)
    assert _onset_root(soft) == pytest.approx(16.636, abs=1e-3)
    peaks = anti_roll.peaks(1, True)
    assert peaks == pytest.approx([0.01363, 0.0479], abs=1e-4)
    assert anti_roll.omega[np.argmax(anti_roll.curves(1, True)[1])] == pytest.approx(25.81, abs=0.01)
    assert [z.size for z in anti_roll.danger_zones(ROLLOVER_7DEG)] == [0, 0]
    assert anti_roll.danger_zones(0.02)[1] == pytest.approx(np.array([[25.39, 26.15]]), abs=0.01)


# --- Figs. 14-15: the mass-centre position ---------------------------------------------

def test_fig14_15_roll_against_p(mass_centre):
    sep, lin = mass_centre.peaks(1, True), mass_centre.peaks(1, False)
    p = mass_centre.values
    assert sep[-1] < 1e-12 and lin[-1] < 1e-12  # p = 0.5: no roll
    assert np.all(np.diff(sep) < 0) and np.all(np.diff(lin) < 0)  # grows as p leaves 0.5
    assert sep[0] == pytest.approx(0.1179, abs=1e-4)
    assert np.abs(mass_centre.relative_difference(1)).max() < 1e-3  # the "16 %" differs
    slope = lin[:-1] / (0.5 - p[:-1])  # "linear, proportional to p" differs
    assert slope[-1] == pytest.approx(0.792, abs=0.002) and slope[0] == pytest.approx(0.589, abs=0.002)


def test_fig15_sixteen_percent_other_readings():
    """Roll at a fixed frequency (20 rad/s, the Fig. 4 road): 40-48 %, not 16 %."""
    rel = []
    for p in (0.30, 0.35, 0.40, 0.45):
        s = sweep(TABLE1.with_ratio(p), Y0, omega=[20.0])
        rel.append((s.separation[0, 1] - s.linear[0, 1]) / s.separation[0, 1])
    assert rel == pytest.approx([0.405, 0.468, 0.483, 0.397], abs=0.003)


def test_fig15_sixteen_percent_time_series_reading():
    """Fig. 14-style max over 0-5 s from rest, vs the contact-only model (g = 100 lifts x_T to 0.13 m)."""
    road = Road.equal(Y0, 20.0)
    rel = []
    for p in (0.30, 0.35, 0.40, 0.45):
        sep = simulate(TABLE1.with_ratio(p), road, 5.0, 5001)
        contact = simulate(replace(TABLE1.with_ratio(p), g=100.0), road, 5.0, 5001)
        assert contact.n_events == 0 and sep.n_events > 0
        rel.append(1.0 - np.abs(contact.q[:, 1]).max() / np.abs(sep.q[:, 1]).max())
    assert rel == pytest.approx([0.381, 0.383, 0.387, 0.392], abs=0.002)


def test_fig15_sixteen_percent_above_separation(mass_centre):
    """Max over the frequencies above S only (12.66 or 20 rad/s): 58-95 %."""
    rel = []
    for lo in (12.66, 20.0):
        above = mass_centre.omega >= lo
        sep = mass_centre.curves(1, True)[:-1, above].max(axis=1)
        lin = mass_centre.curves(1, False)[:-1, above].max(axis=1)
        rel.append((sep - lin) / sep)
    rel = np.concatenate(rel)
    assert rel.min() == pytest.approx(0.582, abs=0.003) and rel.max() == pytest.approx(0.945, abs=0.003)


# --- Eq. 13, Fig. 8 --------------------------------------------------------------------

def test_eq13_speeds():
    assert float(vehicle_speed(6.0, 8.0)) == pytest.approx(3.6 * 8 * 6 / (2 * math.pi))
    assert round(float(vehicle_speed(6.0, 8.0))) == 28
    assert round(float(vehicle_speed(60.0, 2.0))) == 69


def test_eq13_points_a_c_belong_to_2_m():
    def omega_of(v, T):
        return v * 2 * math.pi / (3.6 * T)
    assert omega_of(62, 8.0) == pytest.approx(13.53, abs=0.01)
    assert omega_of(75, 8.0) == pytest.approx(16.36, abs=0.01)
    assert omega_of(62, 2.0) == pytest.approx(54.11, abs=0.01)
    assert omega_of(75, 2.0) == pytest.approx(65.45, abs=0.01)
    res = resonances(TABLE1)
    assert omega_of(62, 2.0) < res.body_peaks[1] < omega_of(75, 2.0)
    amp = linear_response(TABLE1, [omega_of(62, 2.0), omega_of(75, 2.0)]).amplitude
    assert amp[:, 0] == pytest.approx([0.243, 0.212], abs=0.002)
    assert amp[:, 2] == pytest.approx([2.68, 2.86], abs=0.01)
