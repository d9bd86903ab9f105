"""CSV tables: full precision, and a header block that says what they were computed for."""

import io

import numpy as np
import pytest

import halfcar
from halfcar import TABLE1, Road, VehicleParams, bump_profile
from halfcar.tables import parameter_header, to_csv


def test_floats_read_back_bit_for_bit_behind_the_header():
    rng = np.random.default_rng(4)
    x = rng.normal(size=50) * 10.0 ** rng.integers(-12, 6, size=50)
    header = parameter_header(TABLE1, Road.equal(0.1, 20.0))
    text = to_csv({"x": x, "n": np.arange(50)}, header)
    assert all(line.startswith("# ") for line in text.splitlines()[:len(header)])
    table = np.genfromtxt(io.StringIO(text), delimiter=",", names=True, skip_header=len(header))
    assert table.dtype.names == ("x", "n")
    assert np.array_equal(table["x"], x)
    assert np.array_equal(table["n"], np.arange(50))


def test_the_header_names_every_parameter_with_its_unit_the_road_and_the_version():
    car = VehicleParams(k=12345.5, kR=0.0).with_ratio(0.35)
    lines = parameter_header(car, Road(0.05, 0.08, 31.5, 1.25), speed="80 km/h")
    assert lines[0] == f"halfcar {halfcar.__version__}"
    text = "\n".join(lines)
    for name, unit in [("m", "kg"), ("Ix", "kg m^2"), ("m1", "kg"), ("m2", "kg"), ("b1", "m"), ("b2", "m"),
                       ("k", "N/m"), ("c", "N s/m"), ("kt", "N/m"), ("kR", "N m/rad"), ("g", "m/s^2")]:
        line = next(ln for ln in lines if ln.startswith(f"{name} = "))
        value = float(line.split("=")[1].split("[")[0])
        assert value == getattr(car, name)
        assert line.endswith(f"[{unit}]")
    assert "k = 12345.5 [N/m]" in lines
    assert "y01 = 0.05 m" in text and "y02 = 0.08 m" in text and "omega = 31.5 rad/s" in text
    assert "phase (right behind left) = 1.25 rad" in text
    assert "speed: 80 km/h" in lines


def test_a_profile_road_is_named_by_its_description():
    profile = bump_profile(0.4, 0.03, wheels="left")
    lines = parameter_header(TABLE1, profile)
    assert any(ln.startswith("road: ") and profile.description in ln for ln in lines)


def test_columns_of_unequal_length_are_refused():
    with pytest.raises(ValueError, match="same length"):
        to_csv({"a": [1.0, 2.0], "b": [1.0]})
