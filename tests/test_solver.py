"""The exact solver against independent oracles.

* a tight solve_ivp (DOP853) integration of the paper's equations with
  terminal events and a restart per contact mode (tests/reference.py);
* the closed-form linear solution (eigen-decomposition) while all wheels
  stay on the road;
* the event condition itself: the tyre gap is zero at every located switch.
"""

import math

import numpy as np
import pytest
from reference import reference, rhs_factory
from scipy.integrate import solve_ivp

from halfcar import TABLE1, BudgetError, Road, SolverOptions, VehicleParams, natural_frequencies, simulate
from halfcar.solver import MAX_T_END

CASES = {
    # name: (vehicle, y01, y02, omega, t_end); all separate, the ids say how
    "both-wheels-fig4": (TABLE1, 0.1, 0.1, 20.0, 4.0),
    "both-wheels-fig5": (TABLE1, 0.1, 0.1, 30.0, 3.0),
    "unequal-road-asymmetric-p": (VehicleParams().with_ratio(0.35), 0.08, 0.12, 30.0, 3.0),
    "right-wheel-only": (TABLE1, 0.0, 0.08, 25.0, 3.0),
    "short-contacts-near-hop": (TABLE1, 0.05, 0.1, 60.0, 3.0),
    "soft-anti-roll-p03": (VehicleParams(kR=1000.0).with_ratio(0.3), 0.1, 0.1, 45.0, 3.0),
}


@pytest.fixture(scope="module", params=sorted(CASES), ids=sorted(CASES))
def case(request):
    vehicle, y01, y02, omega, t_end = CASES[request.param]
    samples = int(t_end * 200) + 1
    ours = simulate(vehicle, Road(y01, y02, omega), t_end, samples)
    ref = reference(vehicle, y01, y02, omega, t_end, samples)
    return ours, ref


def test_matches_reference_to_1e_8(case):
    ours, ref = case
    np.testing.assert_allclose(ours.t, ref.t, rtol=0, atol=1e-12)
    assert np.abs(ours.q - ref.y[:, :4]).max() <= 1e-8  # m, rad
    assert np.abs(ours.q_dot - ref.y[:, 4:]).max() <= 1e-6  # m/s, rad/s


def test_events_match_reference(case):
    ours, ref = case
    assert ours.n_events > 0
    assert [(e.wheel, e.kind) for e in ours.events] == [(w, k) for _, w, k in ref.events]
    t_ours = np.array([e.t for e in ours.events])
    t_ref = np.array([t for t, _, _ in ref.events])
    assert np.abs(t_ours - t_ref).max() <= 1e-9


def test_gap_is_zero_at_every_event(case):
    ours, _ = case
    v, road = ours.vehicle, ours.road
    x_T = v.static_compressions
    y0 = (road.y01, road.y02)
    for ev, state in zip(ours.events, ours.event_states, strict=True):
        i = ev.wheel - 1
        gap = state[2 + i] - y0[i] * math.sin(road.omega * ev.t) - x_T[i]
        rate = state[6 + i] - y0[i] * road.omega * math.cos(road.omega * ev.t)
        assert abs(gap) <= 1e-9 * max(1.0, abs(rate)) + 1e-12
        # lift-off while the gap opens, touch-down while it closes
        assert (rate >= 0) if ev.kind == "lift-off" else (rate <= 0)


def test_indicators_follow_the_gap(case):
    """I1 = 0.05 / I2 = -0.05 exactly where the reference gap is >= 0 (eqs. 11-12)."""
    ours, ref = case
    v, road = ours.vehicle, ours.road
    gaps = ref.y[:, 2:4] - np.outer(np.sin(road.omega * ref.t), [road.y01, road.y02]) - v.static_compressions
    clear = np.abs(gaps) > 1e-7  # away from the switching instants
    assert np.array_equal(ours.airborne[clear], gaps[clear] >= 0)
    ind = ours.indicators
    assert set(np.unique(ind[:, 0])) <= {0.0, 0.05} and set(np.unique(ind[:, 1])) <= {0.0, -0.05}


def _closed_form(vehicle, y01, y02, omega, t):
    """Linear solution from rest, by eigen-decomposition of the paper's equations."""
    rhs, _ = rhs_factory(vehicle, y01, y02, omega, (False, False))
    unforced, _ = rhs_factory(vehicle, 0.0, 0.0, omega, (False, False))
    A = np.column_stack([unforced(0.0, e) for e in np.eye(8)])
    b = np.asarray(rhs(math.pi / (2 * omega), np.zeros(8)))  # forcing at sin = 1
    X = np.linalg.solve(1j * omega * np.eye(8) - A, b)
    particular = np.outer(np.sin(omega * t), X.real) + np.outer(np.cos(omega * t), X.imag)
    lam, V = np.linalg.eig(A)
    c = np.linalg.solve(V, -X.imag)  # rest at t = 0
    homogeneous = (V[None] * np.exp(np.outer(t, lam))[:, None, :]) @ c
    return particular + homogeneous.real


@pytest.mark.parametrize(("vehicle", "y01", "y02", "omega"), [
    (TABLE1, 0.01, 0.01, 8.0),
    (TABLE1, 0.01, 0.02, 8.0),
    (VehicleParams(kR=1000.0).with_ratio(0.3), 0.002, 0.001, 55.0),
])
def test_in_contact_equals_closed_form(vehicle, y01, y02, omega):
    t_end = 6.0
    ours = simulate(vehicle, Road(y01, y02, omega), t_end, 1201)
    assert ours.n_events == 0
    exact = _closed_form(vehicle, y01, y02, omega, ours.t)
    assert np.abs(ours.q - exact[:, :4]).max() <= 1e-12
    assert np.abs(ours.q_dot - exact[:, 4:]).max() <= 1e-10


def test_steady_start_is_on_the_orbit():
    """initial='steady' starts on the linear steady orbit: one period later it is back."""
    road = Road(0.01, 0.01, 8.0)
    period = 2 * math.pi / road.omega
    ours = simulate(TABLE1, road, 2 * period, 3, initial="steady")
    assert np.abs(ours.q[0] - ours.q[1]).max() < 1e-14
    assert np.abs(ours.q[0] - ours.q[2]).max() < 1e-14


def test_sampling_does_not_change_the_solution():
    """The propagation is exact: coarse and fine outputs agree where they overlap."""
    road = Road.equal(0.1, 20.0)
    coarse = simulate(TABLE1, road, 3.0, 31)
    fine = simulate(TABLE1, road, 3.0, 3001)
    np.testing.assert_allclose(coarse.q, fine.q[::100], rtol=0, atol=1e-11)
    assert [e.kind for e in coarse.events] == [e.kind for e in fine.events]


def test_airborne_fraction_from_events():
    resp = simulate(TABLE1, Road.equal(0.1, 30.0), 4.0, 4001)
    for wheel in (1, 2):
        from_samples = resp.airborne[resp.t >= 2.0, wheel - 1].mean()
        assert resp.airborne_fraction(wheel, 2.0) == pytest.approx(from_samples, abs=2e-3)
        assert resp.lift_offs(wheel) > 0


def test_step_budget_is_refused_not_run():
    with pytest.raises(BudgetError, match="budget"):
        simulate(TABLE1, Road.equal(0.1, 1e4), MAX_T_END, 2)
    with pytest.raises(BudgetError, match="budget"):
        simulate(TABLE1, Road.equal(0.1, 20.0), 10.0, 2, options=SolverOptions(max_steps=100))


def test_event_budget_is_refused():
    with pytest.raises(BudgetError, match="events"):
        simulate(TABLE1, Road.equal(0.1, 30.0), 5.0, 11, options=SolverOptions(max_events=10))


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"t_end": 0.0}, "`t_end`"),
    ({"t_end": -1.0}, "`t_end`"),
    ({"t_end": math.nan}, "`t_end`"),
    ({"t_end": 1e9}, "`t_end`"),
    ({"samples": 1}, "`samples`"),
    ({"samples": 2.5}, "`samples`"),
    ({"samples": 10**9}, "`samples`"),
    ({"initial": "moving"}, "`initial`"),
])
def test_bad_simulate_arguments(kwargs, name):
    with pytest.raises(ValueError, match=name):
        simulate(TABLE1, Road(), **kwargs)


def test_undamped_resonance_from_rest_is_exact():
    """c = 0 and omega on a natural frequency: the response from rest grows without bound, exactly.

    No harmonic particular solution exists there; the flow is summed without one.
    """
    v = VehicleParams(c=0.0)
    w = float(natural_frequencies(v)[2])
    ours = simulate(v, Road.equal(0.0005, w), 1.0, 201)
    ref = reference(v, 0.0005, 0.0005, w, 1.0, 201)
    assert ours.n_events == len(ref.events)
    assert np.abs(ours.q - ref.y[:, :4]).max() <= 1e-12


def test_steady_start_at_undamped_resonance_is_refused():
    """There is no bounded steady state to start on: a clear error, not a huge number."""
    v = VehicleParams(c=0.0)
    w = float(natural_frequencies(v)[0])
    with pytest.raises(ValueError, match="undamped"):
        simulate(v, Road.equal(0.001, w), 1.0, 11, initial="steady")


# --- a run that starts with a wheel in the air -----------------------------------------------------------


def test_a_wheel_in_the_air_at_t0_is_airborne_until_its_first_touch_down():
    """The airborne intervals start at t = 0 when the run does: events, samples and ride metrics agree."""
    from halfcar import ride_metrics

    resp = simulate(TABLE1, Road.equal(0.0, 10.0), 1.0, 1001, initial=[0, 0, 0.05, 0, 0, 0, 0, 0])
    assert resp.airborne[0].tolist() == [True, False]
    first = resp.events[0]
    assert (first.wheel, first.kind) == (1, "touch-down")
    intervals = resp.airborne_intervals(1)
    assert intervals[0] == (0.0, first.t)
    on_samples = float(np.mean(resp.airborne[:, 0]))
    assert abs(resp.airborne_fraction(1) - on_samples) < 2.0 / len(resp.t)
    metrics = ride_metrics(resp)
    assert metrics.airborne_fraction[0] == pytest.approx(resp.airborne_fraction(1), abs=1e-15)
    assert metrics.longest_airborne[0] >= first.t


def test_one_period_from_a_periodic_orbit_has_the_orbits_airborne_fractions():
    """From an orbit's state (a wheel in the air at t = 0), the events give the orbit's own airborne time."""
    from halfcar import periodic_orbit

    vehicle = VehicleParams(kR=3000.0).with_ratio(0.4)
    road = Road(0.08, 0.1, 30.0, 0.7)
    orbit = periodic_orbit(vehicle, road, road_phase=1.3)
    assert orbit.period is not None
    resp = simulate(vehicle, road, orbit.period * 2 * math.pi / road.omega, 4001, initial=orbit.state,
                    road_phase=1.3)
    assert resp.airborne[0].any()  # the case: a flight under way at t = 0
    for wheel in (1, 2):
        assert resp.airborne_fraction(wheel) == pytest.approx(orbit.airborne[wheel - 1], abs=1e-9)


@pytest.mark.parametrize("wheel", [0, 3, 1.5, "1"])
def test_wheel_numbers_are_checked(wheel):
    resp = simulate(TABLE1, Road.equal(0.1, 20.0), 0.5, 11)
    for method in (resp.lift_offs, resp.airborne_intervals, resp.airborne_fraction):
        with pytest.raises(ValueError, match="wheel"):
            method(wheel)


def _bad_calls():
    from halfcar import steady_sweep, sweep
    from halfcar.analysis.speeds import resonances, speed_bands

    road = Road.equal(0.1, 20.0)
    return {
        "no vehicle": lambda: simulate(None, road),
        "no road": lambda: simulate(TABLE1, None),
        "no options": lambda: simulate(TABLE1, road, options=None),
        "complex initial state": lambda: simulate(TABLE1, road, initial=np.zeros(8) + 1j),
        "steady sweep, repeated frequency": lambda: steady_sweep(TABLE1, 0.1, omega=[20.0, 20.0, 20.0]),
        "steady sweep, bad initial": lambda: sweep(TABLE1, 0.1, response="steady", initial="bogus"),
        "steady sweep, NaN t_min": lambda: sweep(TABLE1, 0.1, response="steady", t_min=float("nan")),
        "steady sweep, a window setting": lambda: sweep(TABLE1, 0.1, response="steady", t_min=10.0),
        "negative wavelength": lambda: speed_bands([1.0, 2.0, 3.0], [1.0, 3.0, 1.0], 1.5, wavelengths=[-8.0]),
        "NaN wavelength": lambda: speed_bands([1.0, 2.0, 3.0], [1.0, 3.0, 1.0], 1.5, wavelengths=[np.nan]),
        "2-D wavelengths": lambda: resonances(TABLE1, wavelengths=[[1.0, 2.0], [3.0, 4.0]]),
        "text frequencies": lambda: steady_sweep(TABLE1, 0.1, omega="abc"),
        "a text frequency in a list": lambda: sweep(TABLE1, 0.1, omega=[1.0, "x"]),
    }


@pytest.mark.parametrize("case", sorted(_bad_calls()))
def test_bad_inputs_are_refused_with_a_message(case):
    with pytest.raises(ValueError, match="`"):  # the message names the argument
        _bad_calls()[case]()


def test_solver_options_take_numpy_integers():
    assert SolverOptions(steps_per_period=np.int64(8)).steps_per_period == 8
    assert type(SolverOptions(max_events=np.int32(100)).max_events) is int


def _takes_a_vehicle():
    import inspect

    import halfcar

    names = []
    for name in halfcar.__all__:
        obj = getattr(halfcar, name)
        if inspect.isfunction(obj) and next(iter(inspect.signature(obj).parameters), None) == "vehicle":
            names.append(name)
    return names


@pytest.mark.parametrize("name", _takes_a_vehicle())
def test_every_public_function_refuses_a_non_vehicle_by_name(name):
    import inspect

    import halfcar

    func = getattr(halfcar, name)
    given = {"road": Road.equal(0.1, 20.0), "profile": halfcar.bump_profile(0.5, 0.05), "speed": 30.0,
             "omega": [20.0], "y01": 0.1, "y02": 0.1}
    required = [p.name for p in list(inspect.signature(func).parameters.values())[1:]
                if p.default is inspect.Parameter.empty and p.kind is p.POSITIONAL_OR_KEYWORD]
    with pytest.raises(ValueError, match="`vehicle` must be a VehicleParams"):
        func(None, *(given.get(p, 0.1) for p in required))


@pytest.mark.parametrize("phase", [math.pi / 2, 1.0, -2.0])
def test_from_rest_on_a_lagged_road_the_car_starts_in_static_equilibrium_on_it(phase):
    """With a lag the right road starts off zero; "rest" is the static equilibrium on the road as it
    stands at t = 0 (the oracle's own, from the paper's equations), not a level car on a step."""
    y0, omega = 0.004, 8.0
    road = Road(y0, y0, omega, phase=phase)
    resp = simulate(TABLE1, road, t_end=3.0, samples=301)
    assert not resp.events  # no lift-off: the oracle below integrates the contact equations only

    def lagged(t):
        return y0 * np.sin(omega * t), y0 * np.sin(omega * t - phase)

    rhs, _ = rhs_factory(TABLE1, 0.0, 0.0, omega, (False, False), road=lagged)

    def accelerations(q):
        return np.asarray(rhs(0.0, np.r_[q, np.zeros(4)]))[4:]

    J = np.column_stack([accelerations(e) - accelerations(np.zeros(4)) for e in np.eye(4)])
    q_static = np.linalg.solve(J, -accelerations(np.zeros(4)))
    assert np.abs(q_static).max() > 1e-3  # the right wheel really sits on a lower (or higher) road
    np.testing.assert_allclose(resp.q[0], q_static, rtol=0, atol=1e-15)
    assert np.all(resp.q_dot[0] == 0.0)
    sol = solve_ivp(rhs, (0.0, 3.0), np.r_[q_static, np.zeros(4)], method="DOP853", rtol=1e-12, atol=1e-14,
                    t_eval=resp.t, max_step=1e-3)
    assert np.abs(sol.y.T[:, :4] - resp.q).max() <= 1e-9


@pytest.mark.parametrize(("vehicle", "y02", "phase"), [
    (TABLE1, 1.0, math.pi / 2), (TABLE1, 1.0, -math.pi / 2), (VehicleParams(k=1e6, kR=1e6), 0.6, math.pi / 2),
])
def test_from_rest_on_a_road_too_uneven_for_both_tyres_a_wheel_hangs_in_equilibrium(vehicle, y02, phase):
    """The right road starts 1 m (0.6 m) below or above the left one: with both tyres down one would pull
    on the road, so "rest" has that wheel hanging -- the equilibrium of the paper's equations in that mode."""
    omega = 1.0
    resp = simulate(vehicle, Road(0.0, y02, omega, phase=phase), t_end=0.2, samples=21)
    road = (0.0, y02 * math.sin(-phase))  # at t = 0
    hanging = resp.airborne[0]
    assert hanging.tolist() == ([False, True] if road[1] < 0 else [True, False])
    rhs, x_T = rhs_factory(vehicle, 0.0, 0.0, omega, tuple(hanging), road=lambda t: road)
    acc = np.asarray(rhs(0.0, np.r_[resp.q[0], resp.q_dot[0]]))[4:]
    scale = vehicle.kt * max(x_T) / min(vehicle.m1, vehicle.m2)
    assert np.abs(acc).max() <= 1e-12 * scale  # at rest: no force left over
    gaps = resp.q[0, 2:] - np.array(road) - np.array(x_T)
    assert np.all((gaps > 0.0) == hanging)  # the hanging wheel clear of its road, the other tyre compressed
    if hanging[1]:  # only the right road moves: below the hanging wheel, so the car stays at rest
        assert np.abs(resp.q - resp.q[0]).max() <= 1e-9


def test_from_rest_on_the_papers_in_phase_road_is_the_zero_state():
    resp = simulate(TABLE1, Road.equal(0.1, 20.0), t_end=0.5, samples=3)
    assert np.all(resp.q[0] == 0.0) and np.all(resp.q_dot[0] == 0.0)
