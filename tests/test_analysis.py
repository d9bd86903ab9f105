"""Frequency analysis against closed forms and the time-domain solver."""

import math
from fractions import Fraction

import numpy as np
import pytest
from reference import reference, rhs_factory

import halfcar
from halfcar import (
    TABLE1,
    BudgetError,
    Road,
    SolverOptions,
    VehicleParams,
    body_speed_bands,
    frequency_grid,
    liftoff_onset,
    linear_response,
    natural_frequencies,
    resonances,
    simulate,
    speed_bands,
    sweep,
    vehicle_speed,
)


def _frf_from_equations(vehicle, omega, y01, y02):
    """Steady state of the paper's equations in first-order form (independent of halfcar.model)."""
    rhs, _ = rhs_factory(vehicle, y01, y02, omega, (False, False))
    unforced, _ = rhs_factory(vehicle, 0.0, 0.0, omega, (False, False))
    A = np.column_stack([unforced(0.0, e) for e in np.eye(8)])
    b = np.asarray(rhs(math.pi / (2 * omega), np.zeros(8)))
    return np.linalg.solve(1j * omega * np.eye(8) - A, b)[:4]  # q = Im(X e^{iwt})


@pytest.mark.parametrize("vehicle", [TABLE1, VehicleParams(kR=1000.0).with_ratio(0.33)])
def test_linear_response_is_exact(vehicle):
    omegas = np.array([0.5, 6.3, 20.0, 63.0, 90.0])
    lin = linear_response(vehicle, omegas, 0.1, 0.04)
    for i, w in enumerate(omegas):
        # q = Im(X e^{iwt}); the first-order X of the same convention
        np.testing.assert_allclose(lin.X[i], _frf_from_equations(vehicle, w, 0.1, 0.04), rtol=1e-11)
    np.testing.assert_allclose(lin.tyre, lin.X[:, 2:] - [0.1, 0.04], rtol=1e-15)


def test_quasi_static_limit():
    """At omega -> 0 the car follows the road: x = x1 = x2 = y0, no roll."""
    lin = linear_response(TABLE1, [1e-4], 0.05, 0.05)
    np.testing.assert_allclose(lin.amplitude[0], [0.05, 0.0, 0.05, 0.05], atol=1e-7)


def test_sweep_without_lift_off_equals_linear_to_1e_4():
    """Wheels never leave the road at y0 = 1 mm: the refined peaks are the linear amplitudes.

    t_min = 60 s lets even the slow roll transient (decay 0.59 /s) die out.
    """
    omegas = frequency_grid(1.0, 100.0, 120)
    res = sweep(TABLE1, 0.001, omega=omegas, t_min=60.0)
    assert not res.separates.any()
    rel = np.abs(res.separation - res.linear) / res.linear
    assert rel.max() <= 1e-4
    # bounce and wheel hop settle far better than that
    assert rel[:, [0, 2, 3]].max() <= 1e-8


def test_steady_start_sweep_equals_linear():
    res = sweep(TABLE1, 0.002, 0.001, omega=np.linspace(2, 90, 40), initial="steady")
    assert not res.separates.any()
    np.testing.assert_allclose(res.separation, res.linear, rtol=1e-9)


def test_sweep_peak_is_the_true_maximum_between_samples():
    """The refined peak equals the maximum of a dense reference over the window."""
    omega, t_end = 30.0, 6.0
    res = sweep(TABLE1, 0.1, omega=[omega], t_min=t_end, periods=1.0)
    ref = reference(TABLE1, 0.1, 0.1, omega, t_end, 60001)
    window = ref.t >= t_end / 2
    dense_max = np.abs(ref.y[window, :4]).max(axis=0)
    # the dense grid (0.1 ms) can only under-estimate, by at most v_max * dt / 2 ...
    assert np.all(res.separation[0] >= dense_max - 1e-9)
    # ... and the true peak cannot exceed the dense maximum by more than that
    bound = np.abs(ref.y[window, 4:]).max(axis=0) * 1e-4
    assert np.all(res.separation[0] <= dense_max + bound)


def test_sweep_equals_time_response_statistics():
    omegas = np.array([15.0, 35.0])
    res = sweep(TABLE1, 0.1, omega=omegas, t_min=4.0, periods=1.0)
    for i, w in enumerate(omegas):
        resp = simulate(TABLE1, Road.equal(0.1, w), 4.0, 40001)
        half = resp.t >= 2.0
        sampled = np.abs(resp.q[half]).max(axis=0)
        assert np.all(res.separation[i] >= sampled - 1e-12)
        np.testing.assert_allclose(res.separation[i], sampled, rtol=2e-4)
        for wheel in (1, 2):
            assert res.airborne[i, wheel - 1] == pytest.approx(resp.airborne_fraction(wheel, 2.0), abs=1e-9)


def test_resonant_peaks_sit_near_the_eigenfrequencies():
    nat = natural_frequencies(TABLE1)
    res = sweep(TABLE1, 0.001, omega=frequency_grid(1.0, 100.0, 400), t_min=20.0)
    body_peak = res.omega[np.argmax(res.separation[:, 0])]
    wheel_peak = res.omega[np.argmax(res.separation[:, 2])]
    assert abs(body_peak - nat[0]) / nat[0] < 0.1
    assert abs(wheel_peak - nat[2]) / nat[2] < 0.1


def test_liftoff_onset_predicts_separation():
    """On the steady orbit a wheel lifts just above y0*(omega) and not just below."""
    for omega in (25.0, 45.0):
        onset = liftoff_onset(TABLE1, [omega])
        y_star = float(onset.y0_onset[0])
        wheel = int(onset.first_wheel[0])
        below = simulate(TABLE1, Road.equal(0.995 * y_star, omega), 3.0, 11, initial="steady")
        above = simulate(TABLE1, Road.equal(1.005 * y_star, omega), 3.0, 11, initial="steady")
        assert below.n_events == 0
        assert above.lift_offs(wheel) > 0


def test_onset_first_wheel_is_the_lighter_loaded_one():
    """Mass centre nearer the left wheel (p < 0.5): the right tyre carries less static load."""
    onset = liftoff_onset(VehicleParams().with_ratio(0.3), np.linspace(5, 95, 19))
    assert np.all(onset.first_wheel == 2)
    assert np.all(onset.y0_onset == onset.per_wheel.min(axis=1))


def test_vehicle_speed_eq_13():
    assert vehicle_speed(6.0, 8.0) == pytest.approx(3.6 * 8 * 6 / (2 * math.pi))
    grid = vehicle_speed(np.array([[6.0], [60.0]]), np.array([2.0, 8.0]))
    assert grid.shape == (2, 2)
    with pytest.raises(ValueError, match="`wavelength`"):
        vehicle_speed(6.0, -1.0)


def test_resonances_are_maxima_of_the_body_response():
    res = resonances(TABLE1)
    assert len(res.body_peaks) == 2
    for w, ratio in zip(res.body_peaks, res.body_peak_ratio, strict=True):
        amp = linear_response(TABLE1, [w * (1 - 1e-4), w, w * (1 + 1e-4)]).amplitude[:, 0]
        assert amp[1] == pytest.approx(ratio, rel=1e-12)
        assert amp[1] >= amp[0] and amp[1] >= amp[2]
    np.testing.assert_allclose(res.speeds, 3.6 * np.outer(res.body_peaks, res.wavelengths) / (2 * math.pi))


def test_speed_bands():
    w = np.linspace(1, 10, 901)
    ratio = 1.0 + np.exp(-((w - 5.0) ** 2))  # exceeds 1.5 for |w - 5| < sqrt(ln 2)
    bands = speed_bands(w, ratio, 1.5, wavelengths=[2.0])
    half = math.sqrt(math.log(2.0))
    np.testing.assert_allclose(bands.omega, [[5 - half, 5 + half]], atol=1e-4)
    np.testing.assert_allclose(bands.speeds[0], 3.6 * 2.0 * bands.omega / (2 * math.pi))
    assert speed_bands(w, ratio, 3.0).omega.shape == (0, 2)


def _body_ratio_oracle(vehicle):
    """|x/y0| of the paper's equations on an equal road, vectorised over omega (first-order form)."""
    rhs, _ = rhs_factory(vehicle, 1.0, 1.0, 1.0, (False, False))
    unforced, _ = rhs_factory(vehicle, 0.0, 0.0, 1.0, (False, False))
    A = np.column_stack([unforced(0.0, e) for e in np.eye(8)])
    b = np.asarray(rhs(math.pi / 2, np.zeros(8)))  # the road at its crest: kt y only, no rate term

    def ratio(w):
        w = np.atleast_1d(np.asarray(w, float))
        rhs_b = np.broadcast_to(b[:, None], (w.size, 8, 1))
        return np.abs(np.linalg.solve(1j * w[:, None, None] * np.eye(8) - A, rhs_b)[:, 0, 0])

    return ratio


@pytest.mark.parametrize(("vehicle", "threshold"), [
    (VehicleParams(c=20.0), 1.8),  # the 63 rad/s peak is narrower than the dashboard's 0.25 rad/s grid
    (VehicleParams(c=10.0), 3.0),
    (TABLE1, 1.2),
    (TABLE1, 0.5),  # below the static ratio 1: the band starts at 0 rad/s
    (VehicleParams(c=60.0, kR=2000.0).with_ratio(0.3), 1.1),
    (VehicleParams(c=0.0), 5.0),  # undamped: the poles lie inside their bands
])
def test_body_speed_bands_are_the_exact_exceedance_bands_of_the_equations(vehicle, threshold):
    bands = body_speed_bands(vehicle, threshold, wavelengths=[2.0, 8.0])
    ratio = _body_ratio_oracle(vehicle)
    # every edge is a crossing of the oracle's ratio, to 1e-9 of the frequency
    for lo, hi in bands.omega:
        assert lo < hi
        if lo > 0.0:
            below, above = ratio([lo * (1 - 1e-9), lo * (1 + 1e-9)])
            assert below < threshold < above, (lo, below, above)
        else:
            assert threshold < 1.0
        if hi < 200.0:
            inside, outside = ratio([hi * (1 - 1e-9), hi * (1 + 1e-9)])
            assert inside > threshold > outside, (hi, inside, outside)
    # and no band is missing: a dense scan, finest at the natural frequencies
    natural = natural_frequencies(vehicle)
    scan = np.concatenate([np.geomspace(0.01, 200.0, 40_000),
                           *[w * (1 + np.linspace(-0.02, 0.02, 40_001)) for w in natural]])
    scan = scan[np.abs(scan[:, None] - natural[None, :]).min(axis=1) > 1e-12 * scan]  # no exact pole
    hot = ratio(scan) > threshold
    inside = ((scan[:, None] >= bands.omega[:, 0]) & (scan[:, None] <= bands.omega[:, 1])).any(axis=1)
    near_edge = (np.abs(scan[:, None] - bands.omega.ravel()[None, :]) <= 1e-9 * scan[:, None]).any(axis=1)
    assert np.all((hot == inside) | near_edge), scan[(hot != inside) & ~near_edge][:5]
    speeds = 3.6 * np.array([2.0, 8.0])[:, None, None] * bands.omega / (2 * math.pi)
    np.testing.assert_allclose(bands.speeds, speeds)


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"omega_min": 0.0}, "`omega_min`"),
    ({"omega_min": math.nan}, "`omega_min`"),
    ({"omega_max": -5.0}, "`omega_max`"),
    ({"omega_min": 50.0, "omega_max": 10.0}, "`omega_max`"),
    ({"points": 0}, "`points`"),
    ({"points": 10**7}, "`points`"),
])
def test_bad_grid(kwargs, name):
    with pytest.raises(ValueError, match=name):
        frequency_grid(**kwargs)


def test_separation_point_of_an_unsorted_grid_is_its_lowest_lifting_frequency():
    omegas = [30.0, 10.0, 13.0]  # S is 13 rad/s: 10 stays on the road from rest, 13 and 30 lift
    runs = {w: reference(TABLE1, 0.1, 0.1, w, max(6.0, 40 * math.pi / w), 201) for w in omegas}
    lifts = {w: len(run.events) > 0 for w, run in runs.items()}
    expected = min(w for w in omegas if lifts[w])
    assert lifts == {30.0: True, 10.0: False, 13.0: True}
    got = sweep(TABLE1, 0.1, omega=omegas)
    assert got.separation_omega == expected
    np.testing.assert_array_equal(got.omega, sorted(omegas))
    assert halfcar.analysis.separation_point(TABLE1, 0.1, omega=omegas) == expected


def test_sweep_budget_refused():
    with pytest.raises(BudgetError, match="budget"):
        sweep(TABLE1, 0.1, omega=frequency_grid(1, 100, 400), options=SolverOptions(max_sweep_steps=1000))
    with pytest.raises(ValueError, match="`periods`"):
        sweep(TABLE1, 0.1, omega=[0.001], periods=1e4)


_FORK_SCRIPT = """
import os, sys
import numpy as np
from halfcar import TABLE1, sweep
omegas = [10.0, 20.0, 30.0, 45.0, 60.0, 75.0]
parent = sweep(TABLE1, 0.1, omega=omegas)  # the parent's sweep thread pool is started
read, write = os.pipe()
pid = os.fork()
if pid == 0:
    try:
        os.write(write, sweep(TABLE1, 0.1, omega=omegas).separation.tobytes())
    finally:
        os._exit(0)
os.close(write)
data = b""
while chunk := os.read(read, 4096):
    data += chunk
_, status = os.waitpid(pid, 0)
assert os.waitstatus_to_exitcode(status) == 0
assert np.array_equal(np.frombuffer(data).reshape(parent.separation.shape), parent.separation)
print("same")
"""


def test_sweep_in_a_forked_child():
    """gunicorn workers, Dash background jobs and Celery fork: a child must still sweep.

    The child inherits the parent's sweep thread pool without its threads;
    it must start its own, and give the parent's numbers.  The fork happens
    in a fresh interpreter: forking pytest itself, with whatever threads
    earlier tests left, tests something else (a lock held by one of those
    threads at the fork stays held in the child).
    """
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-c", _FORK_SCRIPT], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and proc.stdout.strip() == "same", proc.stderr[-2000:]


def test_the_sweep_on_threads_is_the_serial_sweep():
    """The blocks of a sweep run in threads, writing to shared outputs: the numbers are the serial run's."""
    from halfcar.solver import steady_peaks, sweep_threads

    omegas = frequency_grid(1, 100, 61)
    t_end = 40 * 2 * np.pi / omegas
    threaded = steady_peaks(TABLE1, 0.1, 0.08, omegas, t_end)
    serial = steady_peaks(TABLE1, 0.1, 0.08, omegas, t_end, serial=True)
    assert sweep_threads() >= 1
    for field in ("peaks", "extension", "airborne", "n_events", "n_steps"):
        np.testing.assert_array_equal(getattr(threaded, field), getattr(serial, field))


# --- an undamped car (c = 0): unbounded on its natural frequencies, exact beside them -----------------

def _exact_undamped(vehicle, omega, y01, y02):
    """``|X|`` of the undamped equations in exact rational arithmetic, for the float data as given.

    The second-order block of the paper's equations in first-order form
    (independent of halfcar.model), ``(-A_qq - omega^2 I) X = b``, solved by
    Gaussian elimination over :class:`fractions.Fraction`.
    """
    unforced, _ = rhs_factory(vehicle, 0.0, 0.0, omega, (False, False))
    A = np.column_stack([unforced(0.0, e) for e in np.eye(8)])
    rhs, _ = rhs_factory(vehicle, y01, y02, omega, (False, False))
    b = np.asarray(rhs(math.pi / (2 * omega), np.zeros(8)))  # the road at sin = 1: X sin(omega t)
    w2 = Fraction(omega) ** 2
    S = [[-Fraction(A[4 + i, j]) - (w2 if i == j else 0) for j in range(4)] for i in range(4)]
    f = [Fraction(b[4 + i]) for i in range(4)]
    for c in range(4):
        p = max(range(c, 4), key=lambda r: abs(S[r][c]))
        S[c], S[p], f[c], f[p] = S[p], S[c], f[p], f[c]
        for r in range(c + 1, 4):
            m = S[r][c] / S[c][c]
            S[r] = [a - m * s for a, s in zip(S[r], S[c], strict=True)]
            f[r] -= m * f[c]
    X = [Fraction(0)] * 4
    for r in reversed(range(4)):
        X[r] = (f[r] - sum(S[r][k] * X[k] for k in range(r + 1, 4))) / S[r][r]
    return np.abs(np.array([float(x) for x in X]))


UNDAMPED = [VehicleParams(c=0.0), VehicleParams.from_ratio(0.5, 1.5, c=0.0), VehicleParams(c=0.0, kR=0.0)]


@pytest.mark.parametrize("vehicle", UNDAMPED)
def test_an_undamped_response_is_infinite_where_it_is_unbounded_and_exact_elsewhere(vehicle):
    for wn in natural_frequencies(vehicle):
        exact = _exact_undamped(vehicle, wn, 0.1, 0.1)
        ours = linear_response(vehicle, [wn], 0.1, 0.1).amplitude[0]
        # on the float nearest omega_n the exact answer is 1e8 and more times the road: unbounded
        blown = exact > 1e6
        assert np.all(np.isinf(ours[blown])), (wn, ours, exact)
        np.testing.assert_allclose(ours[~blown], exact[~blown], rtol=1e-9, atol=1e-12)
        for rel in (1e-5, 1e-8):  # beside it: finite, as the exact (to the rounding of the response's size)
            w = wn * (1 + rel)
            exact = _exact_undamped(vehicle, w, 0.1, 0.1)
            np.testing.assert_allclose(linear_response(vehicle, [w], 0.1, 0.1).amplitude[0], exact,
                                       rtol=1e-6, atol=1e-12 * exact.max())


def test_a_symmetric_undamped_car_does_not_roll_on_an_equal_road_at_any_frequency():
    vehicle = UNDAMPED[1]
    on_modes = linear_response(vehicle, natural_frequencies(vehicle), 0.1, 0.1).amplitude
    assert np.all(on_modes[:, 1] == 0.0)  # the roll modes are not driven, the bounce modes do not roll
    assert np.isinf(on_modes[[1, 3]][:, [0, 2, 3]]).all() and np.isfinite(on_modes[[0, 2]]).all()
    beside = linear_response(vehicle, np.linspace(1.0, 100.0, 50), 0.1, 0.1).amplitude
    assert np.all(beside[:, 1] <= 1e-12 * beside.max(axis=1))


@pytest.mark.parametrize("vehicle", UNDAMPED)
def test_undamped_resonances_are_the_natural_frequencies_the_road_drives_in_the_body(vehicle):
    res = resonances(vehicle)
    unbounded = [w for w in natural_frequencies(vehicle) if _exact_undamped(vehicle, w, 1.0, 1.0)[0] > 1e6]
    np.testing.assert_array_equal(res.body_peaks, unbounded)
    assert np.all(np.isinf(res.body_peak_ratio))
    np.testing.assert_allclose(res.speeds, 3.6 * np.outer(res.body_peaks, res.wavelengths) / (2 * math.pi))


@pytest.mark.parametrize("c", [1e-3, 1.0, 30.0])
def test_lightly_damped_resonances_are_every_peak_of_a_dense_scan(c):
    """Peaks narrower than the grid, and two 0.013 rad/s apart, found and polished to the top."""
    vehicle = VehicleParams(c=c)
    res = resonances(vehicle)
    tops = []
    for wn in natural_frequencies(vehicle):  # a dense scan around every natural frequency
        w = np.linspace(wn * (1 - 2e-3), wn * (1 + 2e-3), 99_999)
        body = linear_response(vehicle, w).amplitude[:, 0]
        i = np.flatnonzero((body[1:-1] > body[:-2]) & (body[1:-1] >= body[2:])) + 1
        for j in i:  # and a second scan across the first one's best three samples
            fine = np.linspace(w[j - 1], w[j + 1], 9_999)
            top = linear_response(vehicle, fine).amplitude[:, 0]
            if all(abs(fine[np.argmax(top)] - t[0]) > 1e-7 * wn for t in tops):  # the scans overlap
                tops.append((fine[np.argmax(top)], top.max()))
    assert len(tops) == len(res.body_peaks)
    for w, top in tops:
        k = np.argmin(np.abs(res.body_peaks - w))
        assert abs(res.body_peaks[k] - w) < 1e-8 * w, (w, res.body_peaks)
        assert res.body_peak_ratio[k] >= top * (1 - 1e-12)  # polished to at least the scans' best
        assert res.body_peak_ratio[k] == pytest.approx(top, rel=1e-7)


def test_a_very_lightly_damped_peak_is_polished_to_its_top():
    """c = 1e-6 N s/m: the peaks are ~1e-8 rad/s wide.  The oracle's own peak -- the root of
    d|x|^2/domega of the paper's equations -- and the reported ratio agree to 1e-10 (minimising |x|
    alone stopped 1e-5 low: a peak is flat to first order)."""
    import scipy.optimize

    vehicle = VehicleParams(c=1e-6)
    unforced, _ = rhs_factory(vehicle, 0.0, 0.0, 1.0, (False, False))
    A = np.column_stack([unforced(0.0, e) for e in np.eye(8)])
    forced, _ = rhs_factory(vehicle, 1.0, 1.0, 1.0, (False, False))
    b = np.asarray(forced(math.pi / 2, np.zeros(8)))  # the unit road's forcing at sin = 1

    def body(w):
        X = np.linalg.solve(1j * w * np.eye(8) - A, b)
        dX = -1j * np.linalg.solve(1j * w * np.eye(8) - A, X)
        return abs(X[0]), 2.0 * float(np.real(np.conj(X[0]) * dX[0]))

    res = resonances(vehicle)
    assert res.body_peaks.size >= 2
    for w, ratio in zip(res.body_peaks, res.body_peak_ratio, strict=True):
        top = scipy.optimize.brentq(lambda x: body(x)[1], w * (1 - 1e-9), w * (1 + 1e-9), xtol=1e-15)
        assert ratio == pytest.approx(body(top)[0], rel=1e-10)
        assert abs(w - top) <= 1e-13 * w
