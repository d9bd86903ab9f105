"""Parameter classes: Table 1 defaults, derived quantities, and one table of bad input."""

import math

import pytest

from halfcar import TABLE1, Road, SolverOptions, VehicleParams
from halfcar.params import FIELD_LIMITS, MIN_AMPLITUDE


def test_defaults_are_table_1():
    v = VehicleParams()
    assert (v.m, v.Ix, v.m1, v.m2, v.b1, v.b2) == (420.0, 820.0, 53.0, 53.0, 0.7, 0.75)
    assert (v.k, v.c, v.kt, v.kR, v.g) == (10000.0, 1000.0, 200000.0, 25000.0, 9.81)
    assert v == TABLE1


def test_static_compressions_eq_7_to_10():
    v = TABLE1
    b = 0.7 + 0.75
    assert v.b == pytest.approx(b, rel=1e-15)
    assert v.p == pytest.approx(0.7 / b, rel=1e-15)
    assert v.x_T1 == pytest.approx((53 + 420 * 0.75 / b) * 9.81 / 200000, rel=1e-14)
    assert v.x_T2 == pytest.approx((53 + 420 * 0.7 / b) * 9.81 / 200000, rel=1e-14)


def test_geometry_from_ratio():
    v = VehicleParams.from_ratio(0.4, b=1.5, m=500.0)
    assert (v.b1, v.b2, v.m) == pytest.approx((0.6, 0.9, 500.0))
    assert v.with_ratio(0.5).b1 == pytest.approx(0.75)
    assert v.with_ratio(0.5).b == pytest.approx(1.5)


def test_integers_are_accepted_as_floats():
    v = VehicleParams(m=400, k=12000)
    assert isinstance(v.m, float) and v.m == 400.0


BAD = [
    (VehicleParams, {"m": -1.0}, "`m`"),
    (VehicleParams, {"m": 0.0}, "`m`"),
    (VehicleParams, {"Ix": math.nan}, "`Ix`"),
    (VehicleParams, {"m1": math.inf}, "`m1`"),
    (VehicleParams, {"m2": -math.inf}, "`m2`"),
    (VehicleParams, {"b1": 0.0}, "`b1`"),
    (VehicleParams, {"b2": -0.1}, "`b2`"),
    (VehicleParams, {"k": 0.0}, "`k`"),
    (VehicleParams, {"c": -1.0}, "`c`"),
    (VehicleParams, {"kt": 1e12}, "`kt`"),
    (VehicleParams, {"kR": -5.0}, "`kR`"),
    (VehicleParams, {"g": 0.0}, "`g`"),
    (VehicleParams, {"m": "420"}, "`m`"),
    (VehicleParams, {"m": True}, "`m`"),
    (VehicleParams, {"m": None}, "`m`"),
    (VehicleParams, {"m": 1e300}, "`m`"),
    (Road, {"y01": -0.01}, "`y01`"),
    (Road, {"y02": math.nan}, "`y02`"),
    (Road, {"y01": 5.0}, "`y01`"),
    (Road, {"omega": 0.0}, "`omega`"),
    (Road, {"omega": -8.0}, "`omega`"),
    (Road, {"omega": math.inf}, "`omega`"),
    (Road.equal, {"y0": -0.1, "omega": 8.0}, "`y0`"),
    (VehicleParams.from_ratio, {"p": 0.0}, "`p`"),
    (VehicleParams.from_ratio, {"p": 1.0}, "`p`"),
    (VehicleParams.from_ratio, {"p": 1.5}, "`p`"),
    (VehicleParams.from_ratio, {"p": math.nan}, "`p`"),
    (VehicleParams.from_ratio, {"p": 0.4, "b": -1.0}, "`b`"),
    (SolverOptions, {"steps_per_period": 2}, "`steps_per_period`"),
    (SolverOptions, {"max_steps": 0}, "`max_steps`"),
    (SolverOptions, {"max_events": 1.5}, "`max_events`"),
]


@pytest.mark.parametrize(("factory", "kwargs", "name"), BAD, ids=[f"{f.__qualname__}-{k}" for f, k, _ in BAD])
def test_bad_input_names_the_field(factory, kwargs, name):
    with pytest.raises(ValueError, match=name):
        factory(**kwargs)


def test_every_field_has_a_box_and_unit():
    for cls in (VehicleParams, Road):
        for name in cls.__dataclass_fields__:
            lo, _, hi, _, unit = FIELD_LIMITS[name]
            assert lo < hi and unit


def test_frozen():
    with pytest.raises(AttributeError):
        TABLE1.m = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("field", ["y01", "y02"])
def test_a_road_amplitude_is_0_or_at_least_the_smallest_resolvable(field):
    for ok in (0.0, MIN_AMPLITUDE, 0.1):
        assert getattr(Road(**{field: ok}), field) == ok
    for tiny in (5e-324, 1e-300, 0.5 * MIN_AMPLITUDE):  # subnormal responses: ratios without digits
        with pytest.raises(ValueError, match=f"`{field}` must be 0 or at least"):
            Road(**{field: tiny})
    with pytest.raises(ValueError, match="`y0` must be 0 or at least"):
        Road.equal(1e-12, 8.0)
