"""The two lift-off boundaries and the separation point, against the full nonlinear solver.

* first lift-off from rest ``y0_rest(omega)``: a run from rest just below it
  never lifts a wheel, just above it does (bisection-free: the exact solver
  with lift-off switched on decides);
* the paper's separation point S of the window sweep is the first grid
  frequency where ``y0 >= y0_rest``;
* the steady (grazing) onset ``y0*``: the period-1 orbit just below it stays
  on the road, just above it lifts (tests/test_steady.py checks the same in omega).
"""

import numpy as np
import pytest

from halfcar import TABLE1, Road, VehicleParams, liftoff_onset, periodic_orbit, rest_onset, simulate, sweep

CARS = [TABLE1, VehicleParams(kR=1000.0).with_ratio(0.35), VehicleParams(m1=40.0, m2=60.0, c=600.0)]


@pytest.mark.parametrize("vehicle", CARS)
@pytest.mark.parametrize("omega", [3.0, 12.7, 20.0, 45.0, 63.0, 95.0])
def test_first_liftoff_from_rest_is_exact(vehicle, omega):
    res = rest_onset(vehicle, [omega])
    y, t_end = float(res.y0_rest[0]), float(res.t_end[0])
    below = simulate(vehicle, Road.equal(y * (1 - 1e-8), omega), t_end, 3)
    above = simulate(vehicle, Road.equal(y * (1 + 1e-8), omega), t_end, 3)
    assert below.n_events == 0
    assert above.n_events > 0
    assert above.events[0].wheel == res.first_wheel[0]


@pytest.mark.parametrize("y0", [0.02, 0.1])
def test_the_separation_point_is_where_the_rest_boundary_is_crossed(y0):
    grid = np.linspace(1, 100, 400)
    res = rest_onset(TABLE1, grid)
    window = sweep(TABLE1, y0, omega=grid)
    assert window.separation_omega == pytest.approx(grid[np.argmax(res.y0_rest <= y0)], abs=0)


@pytest.mark.parametrize("omega", [8.0, 20.0, 45.0])
def test_the_steady_onset_is_the_grazing_amplitude(omega):
    y_star = float(liftoff_onset(TABLE1, [omega]).y0_onset[0])
    under = periodic_orbit(TABLE1, Road.equal(y_star * (1 - 1e-6), omega), period=1)
    over = periodic_orbit(TABLE1, Road.equal(y_star * (1 + 1e-4), omega), period=1)
    assert not under.lifts_off and over.lifts_off


def test_from_rest_a_wheel_lifts_earlier_than_in_the_steady_state():
    """The transient overshoots: at omega = 20 the rest boundary is well below the steady one."""
    rest = rest_onset(TABLE1, [20.0]).y0_rest[0]
    steady = liftoff_onset(TABLE1, [20.0]).y0_onset[0]
    assert rest < 0.7 * steady
