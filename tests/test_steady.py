"""The steady-state frequency response: against the linear FRF, brute-force long runs, and itself.

The continuation is checked against methods that share nothing with it:
long time responses ("brute force": settle, then exact repetition of the
stroboscopic samples), the closed-form linear response, and pairs of runs
from neighbouring states (divergence where the exponent says chaos).
"""

import math
import tempfile

import numpy as np
import pytest
from reference import rhs_factory

import halfcar
from halfcar import (
    TABLE1,
    Road,
    VehicleParams,
    linear_response,
    periodic_orbit,
    simulate,
    steady_sweep,
    sweep,
)
from halfcar.analysis.bifurcation import map_row
from halfcar.cache import ResultCache
from halfcar.ui.compute import PMAP_SIZES
from halfcar.ui.compute import periodicity_map as dashboard_map

Y0 = 0.1


@pytest.fixture(scope="module")
def steady():
    return steady_sweep(TABLE1, Y0)


def _poincare(road, initial, periods):
    """Stroboscopic samples w(kT), k = 0..periods, of a plain time response (brute force)."""
    resp = simulate(TABLE1, road, periods * road.period, periods + 1, initial=initial)
    return np.column_stack([resp.q, resp.q_dot])


def _brute_period(samples, tol=1e-8, longest=16):
    """Least n with w(k+n) = w(k) over the last samples, or 0."""
    tail = samples[-(2 * longest + 1):]
    for n in range(1, longest + 1):
        if np.abs(tail[n:] - tail[:-n]).max() <= tol:
            return n
    return 0


def test_equals_the_linear_frf_below_the_steady_onset(steady):
    onset = steady.steady_onset
    assert onset is not None and 10.0 < onset < 30.0
    below = steady.omega < onset
    assert below.sum() > 20
    assert np.all(steady.period[below] == 1)
    lin = linear_response(TABLE1, steady.omega[below], Y0, Y0).amplitude
    assert np.abs(steady.amplitude[below] / lin - 1).max() <= 1e-10


def test_below_the_onset_the_multipliers_are_the_oracles_linear_modes(steady):
    """The sweep takes the contact orbit in closed form there; the oracle's equations and the
    kernel's shooting (which shares nothing with the closed form) say the same."""
    modes = _oracle_modes(TABLE1)
    for i in np.flatnonzero(steady.omega < steady.steady_onset)[::9]:
        w = float(steady.omega[i])
        exact = np.exp(modes * 2 * math.pi / w)
        assert np.abs(np.sort_complex(steady.multipliers[i]) - np.sort_complex(exact)).max() <= 1e-10
        shot = periodic_orbit(TABLE1, Road.equal(Y0, w), period=1)
        assert not shot.lifts_off
        assert np.abs(shot.amplitude - steady.amplitude[i]).max() <= 1e-10 * np.abs(shot.amplitude).max()


def test_with_a_phase_between_the_tracks_it_is_the_linear_frf_until_a_wheel_lifts():
    car = VehicleParams().with_ratio(0.4)
    res = steady_sweep(car, 0.05, omega=np.linspace(2.0, 30.0, 15), phase=1.1)
    lin = linear_response(car, res.omega, 0.05, 0.05, 1.1)
    down = np.all(np.abs(lin.tyre) < np.asarray(car.static_compressions), axis=1)
    first_lift = int(np.argmin(down)) if not down.all() else down.size
    assert 3 <= first_lift
    assert np.abs(res.amplitude[:first_lift] / lin.amplitude[:first_lift] - 1).max() <= 1e-10
    assert not np.any(res.airborne[:first_lift])
    if first_lift < down.size:
        assert np.any(res.airborne[first_lift] > 0)


def _oracle_modes(vehicle):
    unforced, _ = rhs_factory(vehicle, 0.0, 0.0, 1.0, (False, False))
    return np.linalg.eigvals(np.column_stack([unforced(0.0, e) for e in np.eye(8)]))


def test_the_steady_onset_is_where_the_period_one_orbit_starts_to_lift(steady):
    onset = steady.steady_onset
    under = periodic_orbit(TABLE1, Road.equal(Y0, onset - 1e-5), period=1)
    over = periodic_orbit(TABLE1, Road.equal(Y0, onset + 1e-3), period=1)
    assert not under.lifts_off
    assert over.lifts_off


@pytest.mark.parametrize(("omega", "period"), [(30.0, 1), (50.0, 2), (62.3, 4), (88.0, 2), (97.0, 1)])
def test_period_agrees_with_brute_force(steady, omega, period):
    i = int(np.argmin(np.abs(steady.omega - omega)))
    w = float(steady.omega[i])
    assert steady.period[i] == period
    road = Road.equal(Y0, w)
    start = periodic_orbit(TABLE1, road, period=1).state  # the period-1 orbit, stable or not
    samples = _poincare(road, start + 1e-6, 3000)
    assert _brute_period(samples) == period


def test_the_sweep_says_where_there_is_no_period(steady):
    chaos = (steady.omega > 65.0) & (steady.omega < 70.0)
    assert np.all(steady.period[chaos] == 0)
    assert not np.any(steady.stable[chaos])
    # the cloud: per-period peaks of the sampled motion, not one number
    for i in np.flatnonzero(chaos):
        assert steady.period_peaks[i].shape[0] >= 16
        assert np.ptp(steady.period_peaks[i][:, 0]) > 1e-3


def test_period_doubling_is_located_within_1e_3_of_brute_force():
    """Below the located omega the alternation of the samples dies out, above it grows into period 2."""
    res = steady_sweep(TABLE1, Y0, omega=np.linspace(40.0, 43.0, 13))
    pd = [b for b in res.bifurcations if b.kind == "period doubling" and b.period == 1]
    assert len(pd) == 1
    w_pd = pd[0].omega
    assert abs(pd[0].multiplier + 1) < 1e-5
    for side, grows in ((-1e-3, False), (+1e-3, True)):
        road = Road.equal(Y0, w_pd + side)
        orbit = periodic_orbit(TABLE1, road, period=1)
        samples = _poincare(road, orbit.state + np.r_[0, 0, 1e-6, 0, 0, 0, 0, 0], 40_000)
        alternation = np.abs(np.diff(samples[:, 2]))
        early, late = alternation[4000:5000].mean(), alternation[-1000:].mean()
        assert (late > early) == grows


def test_folds_bound_a_band_of_two_stable_period_one_orbits(steady):
    folds = sorted(b.omega for b in steady.bifurcations if b.kind == "fold")
    assert len(folds) == 2
    lo, hi = folds
    assert 0 < hi - lo < 0.2
    for b in steady.bifurcations:
        if b.kind == "fold":
            assert abs(b.multiplier - 1) < 1e-6
    # brute force: inside the band two different stable orbits, reached from two starts
    w = 0.5 * (lo + hi)
    road = Road.equal(Y0, w)
    low = periodic_orbit(TABLE1, road, initial=periodic_orbit(TABLE1, Road.equal(Y0, lo - 0.05)).state)
    high = periodic_orbit(TABLE1, road, initial=periodic_orbit(TABLE1, Road.equal(Y0, hi + 0.05)).state)
    assert low.stable and high.stable and low.period == high.period == 1
    assert high.amplitude[0] > 1.3 * low.amplitude[0]


def test_chaos_only_where_neighbours_diverge():
    res = steady_sweep(TABLE1, Y0, omega=np.linspace(68.0, 72.0, 9), samples=128)
    assert res.chaotic.any()
    i = int(np.flatnonzero(res.chaotic)[0])
    w, lam = float(res.omega[i]), float(res.lyapunov[i])
    road = Road.equal(Y0, w)
    start = _poincare(road, "rest", 400)[-1]
    a = _poincare(road, start, 200)
    b = _poincare(road, start + 1e-10, 200)
    sep = np.abs(a - b).max(axis=1)
    assert sep.max() > 1e4 * sep[1]
    grown = int(np.flatnonzero(sep > 1e-6)[0])
    rate = math.log(sep[grown] / sep[1]) / ((grown - 1) * road.period)
    assert 0.25 * lam < rate < 4 * lam
    # and at a periodic frequency the same test contracts
    road2 = Road.equal(Y0, 50.0)
    s2 = _poincare(road2, "rest", 400)[-1]
    c, d = _poincare(road2, s2, 400), _poincare(road2, s2 + 1e-10, 400)
    assert np.abs(c[-1] - d[-1]).max() < 1e-12


def test_window_and_steady_responses_from_one_entry_point():
    grid = np.linspace(5.0, 15.0, 6)
    window = sweep(TABLE1, 0.01, omega=grid)
    steady_res = sweep(TABLE1, 0.01, omega=grid, response="steady")
    assert steady_res.columns().keys() >= window.columns().keys()
    assert set(steady_res.columns()) - set(window.columns()) == {"period", "stable"}
    with pytest.raises(ValueError, match="`response`"):
        sweep(TABLE1, 0.01, omega=grid, response="peak")


@pytest.mark.parametrize("y01, y02", [(0.1, 0.1), (0.05, 0.12)])
def test_every_grazing_is_where_the_period_1_orbit_starts_to_lift_that_wheel(y01, y02):
    """On the oracle: just below each reported grazing the orbit keeps that tyre down, just above it lifts.

    The second wheel's grazing comes after the first wheel is already in the air, so it is a
    grazing of the nonlinear orbit, not a root of the linear response (which was off by 5e-3 rad/s
    at Table 1 and by ~1 rad/s on the unequal road).
    """
    from reference import reference

    from halfcar import Road, periodic_orbit

    st = steady_sweep(TABLE1, y01, y02, omega=np.linspace(10.0, 40.0, 61))
    grazings = [b for b in st.bifurcations if b.kind == "grazing"]
    assert {b.wheel for b in grazings} == {1, 2}
    for b in grazings:
        for delta, lifts in ((-2e-3, b.gain), (2e-3, not b.gain)):
            omega = b.omega + delta
            orbit = periodic_orbit(TABLE1, Road(y01, y02, omega), period=1)
            ref = reference(TABLE1, y01, y02, omega, 2 * np.pi / omega, 3, y_init=orbit.state, max_step=2e-4)
            assert np.abs(ref.y[-1] - orbit.state).max() < 1e-9  # the oracle agrees it is the period-1 orbit
            lifted = any(wheel == b.wheel and kind == "lift-off" for _, wheel, kind in ref.events)
            assert lifted == lifts, (b, omega)


@pytest.mark.parametrize("call", [
    lambda v: halfcar.steady_sweep(v, 0.05, omega=np.linspace(5, 20, 8)),
    lambda v: halfcar.bifurcation_diagram(v, 0.05, omega=np.linspace(5, 20, 8)),
    lambda v: halfcar.periodicity_map(v, np.linspace(5, 20, 8), [0.05]),
    lambda v: map_row(v, 0.05, np.linspace(5, 20, 8), 60, 16),  # one row, as a worker computes it
    lambda v: dashboard_map(v, next(iter(PMAP_SIZES)), cache=ResultCache(tempfile.mkdtemp()), fan_out=None),
])
def test_an_undamped_car_has_no_steady_state_to_find_and_says_so(call):
    """With c = 0 what the start excites never decays: nothing settles, no attractor is claimed."""
    def unsettled(vehicle):  # the oracle: after 600 road periods, one period on from the one before
        omega, periods, per = 20.0, 600, 16
        run = halfcar.simulate(vehicle, halfcar.Road(0.01, 0.01, omega), t_end=periods * 2 * math.pi / omega,
                               samples=periods * per + 1)
        last, before = run.q[-per - 1:, 0], run.q[-2 * per - 1:-per, 0]  # body bounce x
        return np.abs(last - before).max() / np.abs(last).max()

    undamped = halfcar.VehicleParams(c=0.0)
    assert unsettled(undamped) > 1e-2 and unsettled(halfcar.TABLE1) < 1e-9
    with pytest.raises(ValueError, match=r"without damping \(`c` = 0\) no motion settles"):
        call(undamped)
    assert call(halfcar.VehicleParams(c=1.0)) is not None  # any damping at all: computed


def test_the_cli_says_why_an_undamped_car_has_no_steady_sweep(capsys):
    from halfcar.__main__ import main

    assert main(["sweep", "--response", "steady", "--c", "0", "--points", "8"]) == 2
    err = capsys.readouterr().err
    assert "`--c` = 0" in err and "no motion settles" in err and "Traceback" not in err


def _oracle_extension_excess(vehicle, omegas, y01, y02, phase=0.0):
    """``|x_i - x_ri| - x_Ti`` of the linear steady state on ``omegas``, from the paper's equations (oracle).

    The harmonic road ``y0i sin(omega t - phase_i)`` is the imaginary part of
    ``y0i exp(i (omega t - phase_i))``; the state's complex amplitude solves
    ``(i omega - A) X = B_road R`` with ``A`` and the road's input read off
    the oracle's right-hand side.
    """
    unforced, _ = rhs_factory(vehicle, 0.0, 0.0, 1.0, (False, False))
    A = np.column_stack([unforced(0.0, e) for e in np.eye(8)])
    road = np.array([y01, y02 * np.exp(-1j * phase)])
    # The road enters linearly through the tyre forces: the response to a unit road under wheel i.
    cols = []
    for wheel in range(2):
        unit = rhs_factory(vehicle, float(wheel == 0), float(wheel == 1), math.pi / 2, (False, False))[0]
        cols.append(np.asarray(unit(1.0, np.zeros(8))) - np.asarray(unforced(0.0, np.zeros(8))))
    B = np.column_stack(cols)
    b = vehicle.b1 + vehicle.b2
    x_T = np.array([(vehicle.m1 + vehicle.b2 / b * vehicle.m) * vehicle.g,
                    (vehicle.m2 + vehicle.b1 / b * vehicle.m) * vehicle.g]) / vehicle.kt
    lhs = 1j * np.asarray(omegas)[:, None, None] * np.eye(8) - A
    X = np.linalg.solve(lhs, np.broadcast_to(B @ road, (len(omegas), 8))[..., None])[..., 0]
    return np.abs(X[:, 2:4] - road) - x_T


def _oracle_first_lift(vehicle, y01, y02, lo, hi, step=1e-5, phase=0.0):
    grid = np.arange(lo, hi, step)
    lifts = np.flatnonzero((_oracle_extension_excess(vehicle, grid, y01, y02, phase) > 0).any(axis=1))
    return float(grid[lifts[0]]) if lifts.size else None


def test_a_band_of_lift_off_narrower_than_the_grid_is_the_steady_onset():
    """y0 a millionth above a local minimum of y0*(omega): the linear steady state lifts a wheel on a
    band ~0.01 rad/s wide, far narrower than the grid -- and that band is where the steady motion
    first leaves the road (the closed-form onset and the sweep's attractor both say so)."""
    grid = np.arange(7.5, 8.5, 1e-5)
    excess_per_y0 = _oracle_extension_excess(TABLE1, grid, 1.0, 1.0)  # |ext| / y0 - x_T at y0 = 1
    x_T = np.asarray(TABLE1.static_compressions)
    y0_star = x_T[None, :] / (excess_per_y0 + x_T[None, :])
    j = np.unravel_index(np.argmin(y0_star), y0_star.shape)
    assert 7.6 < grid[j[0]] < 8.4  # an interior local minimum, not a grid end
    y0 = float(y0_star[j]) * (1.0 + 1e-6)
    band_start = _oracle_first_lift(TABLE1, y0, y0, 7.5, 8.5)
    assert band_start is not None
    res = steady_sweep(TABLE1, y0, omega=np.linspace(1.0, 12.0, 45))
    assert res.steady_onset == pytest.approx(band_start, abs=2e-5)
    assert not np.any(res.airborne[res.omega < band_start])


@pytest.mark.parametrize(("vehicle", "y01", "y02", "phase", "lo", "hi"), [
    # a folded branch: a grazing at 37.81 rad/s lies on another sheet (a wheel already in the air)
    (VehicleParams(c=200.0), 0.025, 0.025, 0.0, 37.0, 39.0),
    (VehicleParams(m=1263.0, Ix=188.56, m1=26.857, m2=21.352, b1=0.34641, b2=1.02402, k=76777.0, c=355.38,
                   kt=183999.0, kR=520.47), 0.0784, 0.00132, 0.0, 4.0, 8.0),
])
def test_the_steady_onset_is_where_the_linear_steady_state_first_lifts(vehicle, y01, y02, phase, lo, hi):
    """Not a grazing of some other period-1 orbit: an upward sweep stays on the linear steady state
    (stable, and the only period-1 orbit without lift-off) until that lifts a wheel."""
    res = steady_sweep(vehicle, y01, y02, phase=phase)
    first = _oracle_first_lift(vehicle, y01, y02, lo, hi, phase=phase)
    assert first is not None
    assert _oracle_first_lift(vehicle, y01, y02, 1.0, lo, step=1e-3, phase=phase) is None
    assert res.steady_onset == pytest.approx(first, abs=2e-5)
    below = res.omega < first
    lin = linear_response(vehicle, res.omega[below], y01, y02, phase).amplitude
    assert np.all(res.period[below] == 1) and not np.any(res.airborne[below])
    assert np.abs(res.amplitude[below] / lin - 1).max() <= 1e-10


def test_below_the_onset_a_coarse_grid_follows_the_linear_steady_state_past_a_resonance():
    """A coarse user grid next to a lightly damped resonance, with a phase between the tracks:
    the attractor below the onset is the linear steady state, not an orbit of another sheet."""
    car = VehicleParams(m=1406.525, Ix=703.675, m1=63.931, m2=70.700, b1=0.98193, b2=0.41239, k=69577.5,
                        c=153.487, kt=100867.5, kR=51100.7)
    y0, phase = 0.0032173825, 3.6133938
    res = steady_sweep(car, y0, y0, np.linspace(1.0, 100.0, 120), phase=phase)
    first = _oracle_first_lift(car, y0, y0, 11.0, 12.5, phase=phase)
    assert first is not None and res.steady_onset == pytest.approx(first, abs=2e-5)
    below = res.omega < first
    assert below.sum() >= 13
    lin = linear_response(car, res.omega[below], y0, y0, phase).amplitude
    assert not np.any(res.airborne[below])
    assert np.abs(res.amplitude[below] / lin - 1).max() <= 1e-10


@pytest.mark.parametrize("omega", [45.0, 92.0])
def test_a_sweep_starting_above_the_onset_finds_the_attractor_not_a_false_chaos(omega):
    """Started on the unstable period-1 orbit, the first frequency's motion stayed on it past the
    settling time and was called chaotic; the oracle from the linear steady state settles on period 2."""
    from reference import reference

    from halfcar.model import mode_systems
    from halfcar.solver import linear_steady_state

    got = halfcar.steady_sweep(TABLE1, 0.1, omega=[omega])
    assert got.branch.stable.tolist() == [False]  # the period-1 orbit the old start sat on
    n, per = 200, 400
    T = 2 * math.pi / omega
    z_lin = linear_steady_state(mode_systems(TABLE1, 0.1, 0.1), omega)
    ref = reference(TABLE1, 0.1, 0.1, omega, n * T, n * per + 1, y_init=z_lin)
    strobe = ref.y[::per, :4]  # still settling (|mu| = 0.92 per two periods): period 2 by a wide margin
    assert 50 * np.abs(strobe[-1] - strobe[-3]).max() < np.abs(strobe[-1] - strobe[-2]).max()
    assert got.period[0] == 2 and not got.chaotic[0]
    settled = np.abs(ref.y[-2 * per:, :4]).max(axis=0)
    np.testing.assert_allclose(got.amplitude[0], settled, rtol=1e-3, atol=1e-5)  # roll settles slowest


def test_a_long_step_that_lands_on_another_orbit_is_no_fold_and_the_attractor_is_followed():
    """Table 1 at y0 = 0.1 m on a 2 rad/s grid: the step from the period-8 attractor at 76.49 rad/s to
    78.45 landed on another period-8 orbit, and Brent's method between the two reported a 'fold' with
    |mu| = 1.54.  The attractor continues, stable, as fine continuation and the oracle show."""
    from reference import reference

    grid = np.linspace(4.0, 100.0, 50)
    got = halfcar.steady_sweep(TABLE1, 0.1, omega=grid)
    for b in got.bifurcations:  # a stability change has a multiplier on the unit circle
        if b.kind != "grazing":
            assert abs(abs(b.multiplier) - 1.0) <= 1e-3, b
    i, j = np.searchsorted(grid, [76.0, 78.0])
    assert got.period[i] == got.period[j] == 8 and not got.jump[j]
    # the period-8 orbit followed from 76.49 to 78.45 in 0.1 rad/s steps
    orbit = halfcar.periodic_orbit(TABLE1, Road.equal(0.1, grid[i]), 8, initial=got.state[i])
    np.testing.assert_allclose(orbit.amplitude, got.amplitude[i], rtol=1e-7)
    for w in np.linspace(grid[i], grid[j], 21)[1:]:
        orbit = halfcar.periodic_orbit(TABLE1, Road.equal(0.1, w), 8, initial=orbit.state)
        assert orbit.period == 8
    assert orbit.stable
    np.testing.assert_allclose(got.amplitude[j], orbit.amplitude, rtol=1e-7)
    # the sweep's own state there is a point of that orbit
    other = halfcar.periodic_orbit(TABLE1, Road.equal(0.1, grid[j]), 8, initial=got.state[j])
    np.testing.assert_allclose(other.amplitude, orbit.amplitude, rtol=1e-7)
    # and it is an orbit of the paper's equations
    ref = reference(TABLE1, 0.1, 0.1, grid[j], 8 * 2 * math.pi / grid[j], 3, y_init=orbit.state)
    assert np.abs(ref.y[-1] - orbit.state).max() <= 1e-8 * np.abs(orbit.state).max()


def test_a_period_that_falls_on_the_way_up_is_a_located_reverse_doubling():
    """Table 1, y0 = 0.1 m: the period-4 attractor collapses onto period 2 near 83.45 rad/s, and the
    period-2 orbit regains stability there by a multiplier through -1 -- the oracle's monodromy
    (finite differences of the paper's equations) says so on both sides of the located point."""
    from reference import reference

    got = halfcar.steady_sweep(TABLE1, 0.1)
    (b,) = [b for b in got.bifurcations if b.kind == "period doubling" and 83.0 < b.omega < 84.0]
    assert b.period == 2 and b.gain
    k = int(np.searchsorted(got.omega, b.omega))
    assert got.period[k - 1] == 4 and got.period[k] == 2
    orbit = halfcar.periodic_orbit(TABLE1, Road.equal(0.1, got.omega[k]), 2, initial=got.state[k])
    flips = []
    for w in (b.omega + 0.02, b.omega - 0.02):  # continued down from the stable side
        orbit = halfcar.periodic_orbit(TABLE1, Road.equal(0.1, w), 2, initial=orbit.state)
        T2 = 2 * 2 * math.pi / w
        z = orbit.state
        base = reference(TABLE1, 0.1, 0.1, w, T2, 2, y_init=z).y[-1]
        assert np.abs(base - z).max() <= 1e-8 * np.abs(z).max()  # an orbit of the equations
        eps = 1e-7 * np.r_[np.full(4, 0.1), np.full(4, 0.1 * w)]
        kicked = [reference(TABLE1, 0.1, 0.1, w, T2, 2, y_init=z + e * np.eye(8)[j]).y[-1]
                  for j, e in enumerate(eps)]
        M = np.column_stack([(end - base) / e for end, e in zip(kicked, eps, strict=True)])
        flips.append(np.linalg.eigvals(M).real.min())
    above, below = flips
    assert -1.0 < above < -0.95 and -1.05 < below < -1.0, flips
