"""Road profiles and driving over them, against the standards and an independent integrator.

* ISO 8608: the class values are the standard's; a generated profile's PSD
  (Welch) follows Gd(n) within 25 % over 0.05-2 cycles/m; two tracks have the
  coherence they were asked for.
* Exact lift-off on a piecewise-linear road: event times and states against
  solve_ivp restarted at every road sample and at every switch.
"""

import math
import subprocess
import sys

import numpy as np
import pytest
import scipy.signal
from reference import reference_road

from halfcar import TABLE1, VehicleParams
from halfcar.drive import drive
from halfcar.roads import (
    ISO8608_CLASSES,
    RoadProfile,
    bump_profile,
    iso8608_profile,
    iso8608_psd,
    isotropic_coherence,
    pothole_profile,
    profile_from_csv,
)


def test_class_values_are_the_standards():
    """Geometric means of Gd(n0) at n0 = 0.1 cycles/m: A 16e-6 m^3, 4x per class, H 262144e-6."""
    expected = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6, "E": 4096e-6, "F": 16384e-6,
                "G": 65536e-6, "H": 262144e-6}
    assert ISO8608_CLASSES == pytest.approx(expected, rel=1e-15)
    assert iso8608_psd("C", 0.1) == pytest.approx(256e-6)
    assert iso8608_psd("C", 0.2) == pytest.approx(64e-6)  # w = 2


@pytest.mark.parametrize(("road_class", "seed"), [("A", 1), ("C", 2), ("H", 3)])
def test_profile_psd_follows_the_class(road_class, seed):
    prof = iso8608_profile(road_class, 2000.0, 0.05, seed=seed)
    f, pxx = scipy.signal.welch(prof.left, fs=1 / 0.05, nperseg=4096, detrend="linear")
    band = (f >= 0.05) & (f <= 2.0)
    ratio = pxx[band] / iso8608_psd(road_class, f[band])
    # averaged over neighbouring bins, against the estimate's own scatter
    smoothed = np.convolve(ratio, np.ones(9) / 9, mode="valid")
    assert np.all(np.abs(smoothed - 1) <= 0.25)
    assert abs(np.median(ratio) - 1) <= 0.1


def test_tracks_identical_independent_correlated():
    same = iso8608_profile("C", 1000.0, 0.05, seed=4, tracks="identical")
    assert np.array_equal(same.left, same.right)
    for tracks in ("independent", "correlated"):
        prof = iso8608_profile("C", 2000.0, 0.05, seed=5, tracks=tracks)
        f, coh = scipy.signal.coherence(prof.left, prof.right, fs=20.0, nperseg=2048)
        band = (f > 0.02) & (f < 1.0)
        if tracks == "independent":
            assert np.median(coh[band]) < 0.05
        else:
            expected = isotropic_coherence(f[band], 1.45) ** 2  # magnitude-squared coherence
            assert np.abs(coh[band] - expected).mean() < 0.05
    assert isotropic_coherence(0.0, 1.45) == 1.0
    # w = 2: gamma = a K_1(a), a = 2 pi n b (Kamash and Robson)
    a = 2 * np.pi * 0.3 * 1.45
    from scipy.special import kv

    assert isotropic_coherence(0.3, 1.45) == pytest.approx(a * kv(1, a), rel=1e-12)


def test_same_seed_same_road():
    a = iso8608_profile("D", 100.0, 0.1, seed=7, tracks="correlated")
    b = iso8608_profile("D", 100.0, 0.1, seed=7, tracks="correlated")
    c = iso8608_profile("D", 100.0, 0.1, seed=8, tracks="correlated")
    assert np.array_equal(a.left, b.left) and np.array_equal(a.right, b.right)
    assert not np.array_equal(a.left, c.left)


def test_bump_and_pothole_shapes():
    bump = bump_profile(0.5, 0.05, dx=0.01, wheels="left", lead_in=1.0, lead_out=1.0)
    assert bump.left.max() == pytest.approx(0.05) and np.all(bump.right == 0)
    i = int(np.argmin(np.abs(bump.distance - 1.25)))
    assert bump.left[i] == pytest.approx(0.05, rel=1e-12)
    hole = pothole_profile(0.4, 0.03, dx=0.01, wheels="both")
    assert hole.left.min() == pytest.approx(-0.03) and np.array_equal(hole.left, hole.right)


def test_csv_round_trip_and_errors():
    prof = iso8608_profile("B", 20.0, 0.1, seed=1, tracks="independent")
    again = profile_from_csv(prof.to_csv())
    assert np.array_equal(again.distance, prof.distance) and np.array_equal(again.right, prof.right)
    with pytest.raises(ValueError, match="columns distance,z_left,z_right"):
        profile_from_csv("x,y\n1,2\n")
    with pytest.raises(ValueError, match="row 3"):
        profile_from_csv("distance,z_left,z_right\n0,0,0\n1,zero,0\n")
    with pytest.raises(ValueError, match="strictly increasing"):
        profile_from_csv("distance,z_left,z_right\n0,0,0\n0,0,0\n")


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"road_class": "Z"}, "`road_class`"),
    ({"road_class": "C", "length": -1.0}, "`length`"),
    ({"road_class": "C", "dx": 0.0}, "`dx`"),
    ({"road_class": "C", "tracks": "parallel"}, "`tracks`"),
    ({"road_class": "C", "seed": -3}, "`seed`"),
])
def test_bad_profile_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        iso8608_profile(**kwargs)


CASES = {
    # name: (vehicle, profile, speed km/h); each lifts a wheel
    "bump-both-wheels": (TABLE1, bump_profile(0.5, 0.08, dx=0.02, lead_in=1.0, lead_out=3.0), 30.0),
    "pothole-left": (TABLE1, pothole_profile(0.4, 0.06, dx=0.02, wheels="left", lead_in=1.0, lead_out=3.0),
                     40.0),
    "iso-E-correlated-asymmetric": (VehicleParams(kR=1000.0).with_ratio(0.35),
                                    iso8608_profile("E", 50.0, 0.1, seed=3, tracks="correlated"), 60.0),
    "measured-nonuniform": (TABLE1, RoadProfile(np.array([0, 0.3, 0.5, 0.9, 1.0, 1.7, 4.0]),
                                                np.array([0, 0.0, 0.06, 0.07, 0.0, -0.02, 0.0]),
                                                np.array([0, 0.01, 0.0, 0.08, 0.02, 0.0, 0.0])), 25.0),
}


@pytest.fixture(scope="module", params=sorted(CASES), ids=sorted(CASES))
def drive_case(request):
    vehicle, profile, speed = CASES[request.param]
    ours = drive(vehicle, profile, speed, sample_rate=400.0)
    v = speed / 3.6
    ref = reference_road(vehicle, profile.distance / v, profile.left, profile.right, float(ours.t[-1]),
                         ours.t.size, y_init=np.r_[ours.q[0], ours.q_dot[0]], t_eval=ours.t)
    return ours, ref


def test_drive_matches_the_oracle(drive_case):
    ours, ref = drive_case
    assert ours.n_events > 0
    np.testing.assert_allclose(ours.t, ref.t, rtol=0, atol=1e-12)
    assert np.abs(ours.q - ref.y[:, :4]).max() <= 1e-9
    assert np.abs(ours.q_dot - ref.y[:, 4:]).max() <= 1e-7


def test_drive_events_match_the_oracle(drive_case):
    ours, ref = drive_case
    assert [(e.wheel, e.kind) for e in ours.events] == [(w, k) for _, w, k in ref.events]
    t_ours = np.array([e.t for e in ours.events])
    t_ref = np.array([t for t, _, _ in ref.events])
    assert np.abs(t_ours - t_ref).max() <= 1e-9


def test_starts_in_static_equilibrium_on_a_cross_slope():
    prof = RoadProfile(np.array([0.0, 100.0]), np.array([0.02, 0.02]), np.array([-0.02, -0.02]))
    resp = drive(TABLE1, prof, 50.0)
    assert np.abs(resp.q - resp.q[0]).max() < 1e-12 and resp.n_events == 0
    assert resp.q[0, 1] != 0.0  # rolled on the slope
    assert math.isclose(resp.xr[0, 0], 0.02)


def test_correlated_tracks_lie_one_track_width_of_the_car_apart():
    """The dashboard's and the CLI's ISO roads take the car's track width b (it sets the coherence)."""
    from halfcar.ui.roads import ISO_DX, RideRoad

    choice = RideRoad(kind="iso", speed=60.0, length=200.0, road_class="C", seed=3, tracks="correlated")
    wide, narrow = choice.profile(2.0), choice.profile(1.2)
    expected = iso8608_profile("C", 200.0, ISO_DX, 3, "correlated", track_width=2.0)
    np.testing.assert_array_equal(wide.right, expected.right)
    assert not np.array_equal(wide.right, narrow.right)
    cli = subprocess.run([sys.executable, "-m", "halfcar", "road", "--class", "C", "--length", "200", "--dx",
                          str(ISO_DX), "--seed", "3", "--tracks", "correlated", "--b", "2.0"],
                         capture_output=True, text=True, timeout=120)
    rows = [line.split(",") for line in cli.stdout.splitlines()[1:] if not line.startswith("#")]
    np.testing.assert_array_equal(np.array(rows[1:], dtype=float)[:, 2], expected.right)
