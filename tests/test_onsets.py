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


# --- the separation point S without the sweep (the dashboard's status line) ------------------------

_rng = np.random.default_rng(11)


def _random_car(rng) -> VehicleParams:
    return VehicleParams(m=rng.uniform(200, 800), k=rng.uniform(5000, 40000), c=rng.uniform(0, 4000),
                         kR=rng.uniform(0, 50000), Ix=rng.uniform(300, 1500), m1=rng.uniform(25, 80),
                         m2=rng.uniform(25, 80), kt=rng.uniform(1e5, 5e5)).with_ratio(rng.uniform(0.3, 0.7))


SEPARATION_CASES = [
    (TABLE1, 0.1, 0.1), (TABLE1, 0.01, 0.01), (TABLE1, 0.1345, 0.1345), (TABLE1, 0.005, 0.005),
    (TABLE1, 0.0, 0.0), (TABLE1, 0.03, 0.08), (TABLE1, 0.15, 0.0),
    (VehicleParams(c=0.0), 0.05, 0.05),  # undamped: the transient never decays
    (VehicleParams(kR=0.0).with_ratio(0.7), 0.02, 0.06),
    *((_random_car(_rng), y1, y2) for y1, y2 in [(0.1, 0.1), (0.02, 0.02), (0.05, 0.11), (0.15, 0.15),
                                                  (0.008, 0.008), (0.07, 0.07), (0.12, 0.03), (0.04, 0.04)]),
]


@pytest.mark.parametrize(("vehicle", "y01", "y02"), SEPARATION_CASES)
def test_the_separation_point_without_the_sweep_is_the_sweeps(vehicle, y01, y02):
    """The closed-form contact motion finds the window sweep's S exactly (the same grid frequency)."""
    from halfcar.analysis.onset import separation_point

    grid = np.linspace(1, 100, 400)
    assert separation_point(vehicle, y01, y02, grid) == sweep(vehicle, y01, y02, omega=grid).separation_omega


def test_the_separation_point_falls_back_to_the_runs_where_the_modes_are_not_trusted(monkeypatch):
    from halfcar.analysis import onset

    grid = np.linspace(1, 100, 400)
    expected = sweep(TABLE1, 0.05, omega=grid).separation_omega
    monkeypatch.setattr(onset, "_MAX_COND", 0.0)  # every car's modes "ill-conditioned": the runs decide
    assert onset.separation_point(TABLE1, 0.05, 0.05, grid) == expected
    monkeypatch.setattr(onset, "_MAX_COND", 1e8)
    # a scan that cannot tell at any frequency: the exact run decides each one
    monkeypatch.setattr(onset._ContactMotion, "lifts", lambda self, js, horizon: np.full(js.size, -1))
    assert onset.separation_point(TABLE1, 0.05, 0.05, grid) == expected


def test_the_contact_motion_is_the_exact_run_with_the_tyres_held_down():
    """The closed form's largest tyre extension per metre is the kernel's (rest_onset), to 1e-9."""
    from halfcar.analysis.onset import _ContactMotion

    grid = np.array([2.0, 7.3, 12.7, 20.0, 45.0, 63.0, 95.0])
    res = rest_onset(TABLE1, grid)
    motion = _ContactMotion(TABLE1, 1.0, 1.0, grid)
    for j, omega in enumerate(grid):
        t = np.linspace(0.0, res.t_end[j], 400_001)
        peak = motion.at(np.full(t.size, j), t).max(axis=0)
        assert peak == pytest.approx(np.array(TABLE1.static_compressions) / res.per_wheel[j], rel=1e-6), omega


def test_the_onset_boundary_split_by_the_wheel_that_lifts_first():
    """Each wheel's part of y0*(omega) is where it lifts first (plus the neighbours that join the parts)."""
    from halfcar import liftoff_onset

    onset = liftoff_onset(TABLE1, np.linspace(1.0, 100.0, 400))
    left, right = onset.boundary(1), onset.boundary(2)
    assert np.all(np.isfinite(left) | np.isfinite(right))
    assert np.array_equal(np.fmin(left, right), onset.y0_onset)  # where both are drawn, the lower is y0*
    for wheel, part in ((1, left), (2, right)):
        own = onset.first_wheel == wheel
        assert np.array_equal(part[own], onset.y0_onset[own])
        assert np.isnan(part[~own]).sum() >= (~own).sum() - 2 * np.count_nonzero(np.diff(own))
    assert {1, 2} <= set(onset.first_wheel.tolist())  # Table 1: the lead changes with omega
    with pytest.raises(ValueError, match="wheel"):
        onset.boundary(0)
