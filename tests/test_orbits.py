"""Periodic orbits by shooting, against the independent solve_ivp oracle and closed forms.

* the orbit from ``periodic_orbit``, integrated n road periods by the
  oracle, returns to itself;
* its Floquet multipliers (eigenvalues of the exact monodromy, built on the
  claim that the saltation matrix is the identity) agree with those of a
  central finite-difference monodromy of the oracle -- on orbits that lift
  a wheel, where a wrong saltation would show;
* below lift-off the multipliers are ``exp(lambda 2 pi / omega)`` of the
  linear modes, from an eigen-decomposition of the paper's equations.
"""

import math

import numpy as np
import pytest
from reference import reference, rhs_factory

from halfcar import TABLE1, Road, VehicleParams, periodic_orbit, simulate

ORBIT_CASES = {
    # name: (vehicle, y01, y02, omega); the orbits lift a wheel, most are not period 1
    "p1-liftoff-w20": (TABLE1, 0.1, 0.1, 20.0),
    "p2-w45": (TABLE1, 0.1, 0.1, 45.0),
    "p4-w80": (TABLE1, 0.1, 0.1, 80.0),
    "asymmetric-p035-unequal-road": (VehicleParams().with_ratio(0.35), 0.08, 0.1, 30.0),
    "soft-anti-roll": (VehicleParams(kR=1000.0).with_ratio(0.4), 0.1, 0.1, 35.0),
}


@pytest.fixture(scope="module", params=sorted(ORBIT_CASES), ids=sorted(ORBIT_CASES))
def orbit_case(request):
    vehicle, y01, y02, omega = ORBIT_CASES[request.param]
    orbit = periodic_orbit(vehicle, Road(y01, y02, omega))
    assert orbit.found, orbit.message
    return vehicle, y01, y02, omega, orbit


def _oracle_map(vehicle, y01, y02, omega, n, z):
    return reference(vehicle, y01, y02, omega, n * 2 * math.pi / omega, 2, y_init=z).y[-1]


def test_orbit_returns_to_itself_under_the_oracle(orbit_case):
    vehicle, y01, y02, omega, orbit = orbit_case
    assert orbit.residual <= 1e-10
    assert orbit.lifts_off
    back = _oracle_map(vehicle, y01, y02, omega, orbit.period, orbit.state)
    assert np.abs(back - orbit.state).max() <= 1e-8


def test_multipliers_match_a_finite_difference_monodromy_of_the_oracle(orbit_case):
    """Saltation = identity at lift-off and touch-down (the tyre force is continuous there)."""
    vehicle, y01, y02, omega, orbit = orbit_case
    n = orbit.period
    J = np.empty((8, 8))
    for j in range(8):
        dz = np.zeros(8)
        dz[j] = 1e-6 * (1.0 if j < 4 else omega)
        plus = _oracle_map(vehicle, y01, y02, omega, n, orbit.state + dz)
        minus = _oracle_map(vehicle, y01, y02, omega, n, orbit.state - dz)
        J[:, j] = (plus - minus) / (2 * dz[j])
    assert np.abs(J - orbit.monodromy).max() <= 1e-6 * np.abs(J).max()
    fd = np.linalg.eigvals(J)
    for mu in orbit.multipliers:
        assert np.min(np.abs(fd - mu)) <= 1e-6


def _linear_modes(vehicle):
    unforced, _ = rhs_factory(vehicle, 0.0, 0.0, 1.0, (False, False))
    A = np.column_stack([unforced(0.0, e) for e in np.eye(8)])
    return np.linalg.eigvals(A)


@pytest.mark.parametrize(("vehicle", "y0", "omega"), [
    (TABLE1, 0.1, 5.0),
    (TABLE1, 0.01, 40.0),
    (VehicleParams(kR=1000.0).with_ratio(0.3), 0.005, 12.0),
])
def test_below_liftoff_the_multipliers_are_the_linear_modes(vehicle, y0, omega):
    orbit = periodic_orbit(vehicle, Road.equal(y0, omega), period=1)
    assert orbit.period == 1 and not orbit.lifts_off
    exact = np.exp(_linear_modes(vehicle) * 2 * math.pi / omega)
    for mu in exact:
        assert np.min(np.abs(orbit.multipliers - mu)) <= 1e-10
    assert orbit.stable


def test_the_period_is_found_and_is_the_least_one():
    orbit = periodic_orbit(TABLE1, Road.equal(0.1, 80.0))
    assert orbit.period == 4
    assert orbit.points.shape == (4, 8)
    # no divisor of 4 is a period: the Poincare points are distinct
    assert np.abs(orbit.points[2] - orbit.points[0]).max() > 1e-4
    assert orbit.stable and orbit.instability is None
    assert "period 4" in orbit.message


def test_asked_period_that_is_a_multiple_returns_the_least_period():
    orbit = periodic_orbit(TABLE1, Road.equal(0.1, 20.0), period=3)
    assert orbit.period == 1


def test_an_unstable_orbit_is_named_by_its_multiplier():
    """Above the first period doubling the period-1 orbit still exists, unstable through -1."""
    orbit = periodic_orbit(TABLE1, Road.equal(0.1, 50.0), period=1)
    assert orbit.found and not orbit.stable
    assert orbit.instability == "flip"
    assert orbit.multipliers[0].real < -1.0


def test_chaos_is_reported_not_raised():
    orbit = periodic_orbit(TABLE1, Road.equal(0.1, 70.0))
    assert orbit.period is None and not orbit.found
    assert "no stable periodic orbit" in orbit.message
    assert np.all(np.isnan(orbit.multipliers))


def test_simulate_from_the_orbit_stays_on_it():
    """Start anywhere: a time response started on the orbit is periodic from t = 0."""
    orbit = periodic_orbit(TABLE1, Road.equal(0.1, 45.0))
    period = 2 * math.pi / 45.0
    resp = simulate(TABLE1, Road.equal(0.1, 45.0), 4 * period, 5, initial=orbit.state)
    assert resp.initial == "state"
    states = np.column_stack([resp.q, resp.q_dot])
    assert np.abs(states[2] - states[0]).max() <= 1e-10
    assert np.abs(states[1] - states[0]).max() > 1e-3  # period 2, not 1
    peaks = np.abs(resp.q).max(axis=0)
    assert np.all(peaks <= orbit.amplitude * (1 + 1e-9))


def test_road_phase_shifts_the_start():
    """Starting a quarter period later is the same motion, shifted in time."""
    road = Road.equal(0.05, 30.0)
    period = road.period
    from_zero = simulate(TABLE1, road, 2.0, 801)
    k = 200  # t = 0.5 s
    later_state = np.r_[from_zero.q[k], from_zero.q_dot[k]]
    phase = road.omega * from_zero.t[k]
    shifted = simulate(TABLE1, road, 1.5, 601, initial=later_state, road_phase=phase)
    np.testing.assert_allclose(shifted.q, from_zero.q[k:], rtol=0, atol=1e-12)
    assert period > 0


@pytest.mark.parametrize(("initial", "match"), [
    (np.zeros(7), "8 numbers"),
    ([0.0] * 7 + [math.nan], r"`initial\[7\]`"),
    (np.zeros((2, 8)), "8 numbers"),
    ([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e9], r"`initial\[7\]`"),
    ("moving", "`initial`"),
    (["a"] * 8, "`initial`"),
])
def test_bad_initial_states_are_refused_clearly(initial, match):
    with pytest.raises(ValueError, match=match):
        simulate(TABLE1, Road.equal(0.1, 20.0), 1.0, 11, initial=initial)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"period": 0}, "`period`"),
    ({"period": 2.5}, "`period`"),
    ({"max_period": 100}, "`max_period`"),
    ({"settle": -1}, "`settle`"),
    ({"initial": [1.0]}, "`initial`"),
    ({"tol": 0.0}, "`tol`"),
])
def test_bad_orbit_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        periodic_orbit(TABLE1, Road.equal(0.1, 20.0), **kwargs)


def test_a_barely_damped_car_is_said_to_repeat_but_not_called_stable():
    """c = 1e-6 N s/m: the linear steady state repeats with period 1, but its multiplier is within
    the unit-circle tolerance of 1 -- said so, with the multiplier of the paper's equations."""
    import re

    v = VehicleParams(c=1e-6)
    omega = 20.0
    got = periodic_orbit(v, Road.equal(0.01, omega))
    assert got.period is None
    unforced, _ = rhs_factory(v, 0.0, 0.0, omega, (False, False))
    A = np.column_stack([unforced(0.0, e) for e in np.eye(8)])
    mu = np.exp(np.linalg.eigvals(A).real.max() * 2 * np.pi / omega)
    said = float(re.search(r"repeats with period 1, but its largest multiplier, ([0-9.]+),", got.message)[1])
    assert said == pytest.approx(mu, abs=1e-11) and 1 - 1e-9 < mu < 1
