"""Property-based tests over the whole parameter box (hypothesis).

Every input the parameter classes accept must give finite numbers within the
work budget -- or a clear ValueError (BudgetError for over-budget requests),
never a crash, a hang or a NaN.
"""

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from halfcar import (
    TABLE1,
    BudgetError,
    Road,
    VehicleParams,
    liftoff_onset,
    linear_response,
    periodic_orbit,
    simulate,
    steady_sweep,
    sweep,
)
from halfcar.params import FIELD_LIMITS, MIN_AMPLITUDE


def _box(name, lo=None, hi=None):
    low, low_incl, high, _, _ = FIELD_LIMITS[name]
    low = low if lo is None else lo
    high = high if hi is None else hi
    if name in ("y0", "y01", "y02") and low == 0.0:  # 0, or an amplitude of at least MIN_AMPLITUDE
        return st.just(0.0) | st.floats(min_value=MIN_AMPLITUDE, max_value=high, allow_nan=False)
    return st.floats(min_value=low, max_value=high, exclude_min=not low_incl and lo is None,
                     allow_nan=False, allow_infinity=False)


# Log-uniform over the whole accepted box (positive fields), so that tiny and
# huge values are both drawn.
def _log_box(name):
    low, _, high, _, _ = FIELD_LIMITS[name]
    low = max(low, 1e-6 * high * 1e-6)
    return st.floats(min_value=math.log10(low), max_value=math.log10(high)).map(lambda e: 10.0**e)


vehicles = st.builds(
    VehicleParams,
    m=_log_box("m"), Ix=_log_box("Ix"), m1=_log_box("m1"), m2=_log_box("m2"),
    b1=_log_box("b1"), b2=_log_box("b2"), k=_log_box("k"), c=_box("c"), kt=_log_box("kt"),
    kR=_box("kR"), g=_log_box("g"),
)
realistic = st.builds(
    VehicleParams,
    m=_box("m", 100, 3000), Ix=_box("Ix", 50, 5000), m1=_box("m1", 10, 200), m2=_box("m2", 10, 200),
    b1=_box("b1", 0.3, 1.2), b2=_box("b2", 0.3, 1.2), k=_box("k", 5e3, 2e5), c=_box("c", 100, 1e4),
    kt=_box("kt", 5e4, 1e6), kR=_box("kR", 0, 2e5),
)
roads = st.builds(Road, y01=_box("y01"), y02=_box("y02"), omega=_log_box("omega"))


def _finite(resp):
    return all(np.all(np.isfinite(a)) for a in (resp.q, resp.q_dot, resp.xr, resp.event_states))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(vehicle=vehicles, road=roads, t_end=st.floats(0.01, 3.0))
def test_any_accepted_input_is_finite_or_refused(vehicle, road, t_end):
    try:
        resp = simulate(vehicle, road, t_end, 51)
    except BudgetError:
        return  # refused up front, with a message: acceptable
    except ValueError as exc:
        assert "`" in str(exc)  # names the parameter
        return
    assert _finite(resp)
    assert resp.t[-1] == pytest.approx(t_end)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(vehicle=realistic, y0=_box("y0", 0.0, 0.2), omega=st.floats(0.5, 150.0))
def test_realistic_cars_run_and_conserve_contact_logic(vehicle, y0, omega):
    resp = simulate(vehicle, Road.equal(y0, omega), 2.0, 201)
    assert _finite(resp)
    x_T = np.array(vehicle.static_compressions)
    for ev, state in zip(resp.events, resp.event_states, strict=True):
        i = ev.wheel - 1
        gap = state[2 + i] - y0 * math.sin(omega * ev.t) - x_T[i]
        assert abs(gap) < 1e-8
    # events alternate per wheel: lift-off, touch-down, lift-off, ...
    for wheel in (1, 2):
        kinds = [e.kind for e in resp.events if e.wheel == wheel]
        assert all(a != b for a, b in itertools.pairwise(kinds))
        assert not kinds or kinds[0] == "lift-off"


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(vehicle=realistic, y0=_box("y0", 0.0, 0.2))
def test_sweeps_are_finite(vehicle, y0):
    try:
        res = sweep(vehicle, y0, omega=np.linspace(1.0, 100.0, 12), t_min=2.0, periods=5.0)
    except BudgetError:
        return
    assert np.all(np.isfinite(res.separation)) and np.all(np.isfinite(res.linear))
    assert np.all((res.airborne >= 0) & (res.airborne <= 1))


@settings(max_examples=40, deadline=None)
@given(vehicle=vehicles)
def test_linear_analysis_is_finite(vehicle):
    w = np.array([0.5, 5.0, 50.0, 500.0])
    lin = linear_response(vehicle, w)
    onset = liftoff_onset(vehicle, w)
    assert np.all(np.isfinite(lin.X))
    assert np.all(onset.y0_onset > 0)


def test_mass_centre_sweep_that_once_chattered():
    """Regression: p = 0.33, omega = 87.35 rad/s produced 10^6 zero-length events."""
    omega = np.linspace(1.0, 100.0, 400)[348]
    res = sweep(TABLE1.with_ratio(0.32999999999999996), 0.1, omega=[omega])
    assert 0 < res.n_events[0] < 1000


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(vehicle=realistic, y01=_box("y01", 0.0, 0.15), y02=_box("y02", 0.0, 0.15), omega=st.floats(5.0, 120.0))
@example(vehicle=VehicleParams(m=2317.9375, Ix=50.0, m1=10.0, m2=88.0, b1=0.4448803767742925,
                               b2=1.1901976578366267, k=5000.0, c=100.0, kt=50000.0, kR=139210.0, g=9.81),
         y01=0.0, y02=0.13517403994717103, omega=91.75)  # found by CI: the oracle's cap stepped over contacts
def test_random_cars_match_the_reference(vehicle, y01, y02, omega):
    """Random cars and roads, lift-off or not: the exact solver equals the tight DOP853 oracle."""
    from reference import default_max_step, reference

    ours = simulate(vehicle, Road(y01, y02, omega), 2.0, 401)
    events = [(e.wheel, e.kind) for e in ours.events]

    def agrees(ref) -> bool:
        return events == [(w, k) for _, w, k in ref.events] and np.abs(ours.q - ref.y[:, :4]).max() <= 1e-8

    ref = reference(vehicle, y01, y02, omega, 2.0, 401)
    if not agrees(ref):
        # The oracle sees an event only as a sign change between its own steps, and its default cap
        # can step over a contact shorter than that (found: a 2.3 t body on an 88 kg wheel at 91.75
        # rad/s, 13 events against 36 on one machine; on another the same 36 events, but located only
        # to 1e-7 s, so that the paths differed by 1.7e-6 m).  With the cap / 10 it has the 36, to
        # 1e-14 s and 2e-14 m: refine it before blaming the solver, and judge against the refined one.
        ref = reference(vehicle, y01, y02, omega, 2.0, 401, max_step=default_max_step(vehicle, omega) / 10)
    assert events == [(w, k) for _, w, k in ref.events]
    assert np.abs(ours.q - ref.y[:, :4]).max() <= 1e-8


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(vehicle=realistic, y01=_box("y01", 0.0, 0.2), y02=_box("y02", 0.0, 0.2), omega=st.floats(2.0, 120.0),
       phase=st.floats(-math.pi, math.pi), period=st.sampled_from([None, 1, 2]))
def test_newton_converges_or_says_why(vehicle, y01, y02, omega, phase, period):
    """Random cars and roads: a periodic orbit that returns to itself, or a report of why there is none."""
    road = Road(y01, y02, omega, phase)
    try:
        orbit = periodic_orbit(vehicle, road, period, settle=100)
    except BudgetError:
        return
    if not orbit.found:
        assert orbit.message.startswith("no ") and np.all(np.isfinite(orbit.state))
        return
    assert 1 <= orbit.period <= 16 and orbit.residual <= 1e-10
    assert np.all(np.isfinite(orbit.multipliers)) and np.all(np.isfinite(orbit.amplitude))
    assert orbit.stable == bool(np.abs(orbit.multipliers).max() < 1.0)
    if period is None:
        assert orbit.stable  # the attractor, never an unstable orbit
    # one more time through the plain time response, from the orbit's state
    resp = simulate(vehicle, road, orbit.period * road.period, 2, initial=orbit.state)
    back = np.r_[resp.q[-1], resp.q_dot[-1]]
    assert np.abs(back - orbit.state).max() <= 1e-8 * max(1.0, float(np.abs(orbit.state).max()))


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(vehicle=realistic, y0=_box("y0", 0.0, 0.2), phase=st.floats(-math.pi, math.pi))
def test_steady_sweeps_classify_every_frequency(vehicle, y0, phase):
    try:
        res = steady_sweep(vehicle, y0, omega=np.linspace(2.0, 100.0, 40), settle=20, samples=16, phase=phase)
    except BudgetError:
        return
    assert np.all(res.period >= 0) and np.array_equal(res.stable, res.period > 0)
    assert np.all(np.isfinite(res.amplitude))
    assert np.all((res.airborne >= 0) & (res.airborne <= 1))
    assert np.all(np.isfinite(res.lyapunov[res.period == 0]))
