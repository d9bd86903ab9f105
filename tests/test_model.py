"""The matrices and mode systems reproduce eqs. 1-6 as the paper writes them."""

import numpy as np
import pytest
import scipy.linalg
from reference import rhs_factory

from halfcar import TABLE1, VehicleParams, matrices, mode_systems, natural_frequencies
from halfcar.model import fastest_rate, mode_index

VEHICLES = [TABLE1, VehicleParams(kR=1000.0).with_ratio(0.3), VehicleParams(c=0.0, m=600.0, Ix=1000.0)]


@pytest.mark.parametrize("vehicle", VEHICLES)
@pytest.mark.parametrize("airborne", [(False, False), (True, False), (False, True), (True, True)])
def test_mode_systems_equal_the_papers_equations(vehicle, airborne):
    """A w + b_sin sin(wt) + b_const equals eqs. 1-6 written out term by term."""
    y01, y02, omega = 0.07, 0.03, 17.0
    systems = mode_systems(vehicle, y01, y02)
    mode = mode_index(*airborne)
    rhs, _ = rhs_factory(vehicle, y01, y02, omega, airborne)
    rng = np.random.default_rng(1)
    for _ in range(5):
        w = rng.normal(scale=0.05, size=8)
        t = rng.uniform(0, 3)
        ours = systems.A[mode] @ w + systems.b_sin[mode] * np.sin(omega * t) + systems.b_const[mode]
        np.testing.assert_allclose(ours, rhs(t, w), rtol=1e-12, atol=1e-9)


def test_matrices_symmetric_and_positive():
    mats = matrices(TABLE1)
    for name in ("M", "C", "K_s", "K"):
        mat = getattr(mats, name)
        np.testing.assert_allclose(mat, mat.T, atol=0)
    assert np.all(np.linalg.eigvalsh(mats.K) > 0)
    assert np.all(np.linalg.eigvalsh(mats.C) > -1e-9)


def test_natural_frequencies_solve_the_characteristic_equation():
    mats = matrices(TABLE1)
    omegas = natural_frequencies(TABLE1)
    assert omegas.shape == (4,) and np.all(np.diff(omegas) >= 0)
    for w in omegas:
        sv = scipy.linalg.svdvals(mats.K - w**2 * mats.M)
        assert sv[-1] / sv[0] < 1e-12
    # Table 1: two body modes near 6.5 rad/s, two wheel-hop modes near 63 rad/s.
    assert 6.0 < omegas[0] < omegas[1] < 7.0
    assert 62.0 < omegas[2] < omegas[3] < 64.0


def test_both_airborne_mode_has_free_fall():
    """With both tyres off the whole car falls: total momentum rate = -(m + m1 + m2) g."""
    v = TABLE1
    systems = mode_systems(v, 0.1, 0.1)
    w = np.zeros(8)
    acc = (systems.A[3] @ w + systems.b_const[3])[4:]
    total = v.m * acc[0] + v.m1 * acc[2] + v.m2 * acc[3]
    assert total == pytest.approx(-(v.m + v.m1 + v.m2) * v.g, rel=1e-13)
    assert np.linalg.matrix_rank(systems.A[3]) < 8  # the rigid-body translation


def test_fastest_rate_is_wheel_hop():
    rate = fastest_rate(mode_systems(TABLE1, 0.1, 0.1))
    assert 60.0 < rate < 66.0
