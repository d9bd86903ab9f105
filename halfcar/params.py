"""Parameters of the roll-plane half-car and of the harmonic road.

Every quantity is in SI units.  The dataclasses are frozen and validate every
field on construction, so an instance that exists is an instance the solver
can run: finite, inside the documented physical box, with a mass centre
strictly between the wheels.  Errors are ``ValueError`` naming the field in
backticks and the offending value, in the style of scipy.

Defaults are Table 1 of Quy et al. (2025), "Wheel-Road Separation Phenomenon
in the Frequency Response of a Half-Car Model".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from numbers import Integral, Real

__all__ = [
    "FIELD_LIMITS",
    "MIN_AMPLITUDE",
    "TABLE1",
    "TRACK_WIDTH",
    "Road",
    "VehicleParams",
    "check_int",
    "check_real",
]

#: Default track width b = b1 + b2 of Table 1 [m].
TRACK_WIDTH = 1.45

#: Physical box of every validated field: (lower, lower_inclusive, upper, upper_inclusive, unit).
#: The bounds are far beyond any road vehicle; they exist so that no accepted
#: input can overflow the numerics (a mass of 5e-324 kg did) or the step
#: budget silently.
FIELD_LIMITS: dict[str, tuple[float, bool, float, bool, str]] = {
    "m": (1e-3, True, 1e5, True, "kg"),
    "Ix": (1e-3, True, 1e5, True, "kg m^2"),
    "m1": (1e-3, True, 1e4, True, "kg"),
    "m2": (1e-3, True, 1e4, True, "kg"),
    "b1": (1e-3, True, 10.0, True, "m"),
    "b2": (1e-3, True, 10.0, True, "m"),
    "k": (0.0, False, 1e8, True, "N/m"),
    "c": (0.0, True, 1e7, True, "N s/m"),
    "kt": (1.0, True, 1e9, True, "N/m"),
    "kR": (0.0, True, 1e8, True, "N m/rad"),
    "g": (1e-3, True, 100.0, True, "m/s^2"),
    "y0": (0.0, True, 1.0, True, "m"),
    "y01": (0.0, True, 1.0, True, "m"),
    "y02": (0.0, True, 1.0, True, "m"),
    "omega": (0.0, False, 1e4, True, "rad/s"),
    "phase": (-2.0 * math.pi, True, 2.0 * math.pi, True, "rad"),
    "p": (0.0, False, 1.0, False, "-"),
    "b": (0.0, False, 20.0, True, "m"),
}


#: The smallest road amplitude other than 0 [m].  Below it the responses (a fraction of the
#: amplitude) run into the subnormal floats, where ratios such as x/y0 lose their digits.
MIN_AMPLITUDE = 1e-9
_AMPLITUDES = ("y0", "y01", "y02")


def check_real(name: str, value: object, limits: tuple[float, bool, float, bool, str] | None = None) -> float:
    """Validate one scalar against its box and return it as float.

    Parameters
    ----------
    name : str
        Parameter name, used in the message; its box is ``FIELD_LIMITS[name]``
        unless ``limits`` is given.
    value : object
        The candidate value; ``bool`` and non-real types are refused.
    limits : tuple (lower, lower_inclusive, upper, upper_inclusive, unit), optional
        The box, for parameters that are not fields.

    Returns
    -------
    float
        The value, converted to a Python float.

    Raises
    ------
    ValueError
        If the value is not a finite real number inside the box.
    """
    if value is None:  # a browser's number box sends nothing when empty or when it refuses its entry
        raise ValueError(f"`{name}` must be a real number, got none "
                         "(the box is empty, or its entry is not one)")
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f"`{name}` must be a real number, got {value!r}")
    v = float(value)
    lo, lo_inclusive, hi, hi_inclusive, unit = FIELD_LIMITS[name] if limits is None else limits
    if not math.isfinite(v):
        raise ValueError(f"`{name}` must be finite, got {v!r}")
    if lo_inclusive and v < lo:
        raise ValueError(f"`{name}` must be >= {lo:g} [{unit}], got {v!r}")
    if not lo_inclusive and v <= lo:
        raise ValueError(f"`{name}` must be > {lo:g} [{unit}], got {v!r}")
    if hi_inclusive and v > hi:
        raise ValueError(f"`{name}` must be <= {hi:g} [{unit}], got {v!r}")
    if not hi_inclusive and v >= hi:
        raise ValueError(f"`{name}` must be < {hi:g} [{unit}], got {v!r}")
    if name in _AMPLITUDES and 0.0 < v < MIN_AMPLITUDE:
        raise ValueError(f"`{name}` must be 0 or at least {MIN_AMPLITUDE:g} [m] (a smaller amplitude "
                         f"loses the arithmetic's digits), got {v!r}")
    return v


def check_int(name: str, value: object, lo: int, hi: int) -> int:
    """Validate an integer count in ``[lo, hi]`` and return it as int.

    Raises
    ------
    ValueError
        If ``value`` is not an integer (bools refused) or outside the range.
    """
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ValueError(f"`{name}` must be an integer, got {value!r}")
    v = int(value)
    if not lo <= v <= hi:
        raise ValueError(f"`{name}` must be in [{lo}, {hi}], got {v}")
    return v


def _validate_all(obj: object) -> None:
    for f in fields(obj):
        object.__setattr__(obj, f.name, check_real(f.name, getattr(obj, f.name)))


@dataclass(frozen=True)
class VehicleParams:
    """The 4-DOF roll-plane half-car (eqs. 1-6 of the paper).

    Parameters
    ----------
    m : float
        body mass [kg].
    Ix : float
        body roll moment of inertia [kg m^2].
    m1, m2 : float
        left and right wheel (unsprung) masses [kg].
    b1, b2 : float
        lateral distances from the mass centre to the left and right
        suspension [m]; the track is ``b = b1 + b2``.
    k : float
        suspension stiffness, each side [N/m].
    c : float
        suspension damping, each side [N s/m]; may be 0.
    kt : float
        tyre stiffness, each side [N/m].
    kR : float
        anti-roll bar stiffness acting on the body roll [N m/rad]; may be 0.
        (The paper quotes it in N/m; eq. 2 uses it as ``kR * phi``.)
    g : float
        gravitational acceleration [m/s^2].
    """

    m: float = 420.0
    Ix: float = 820.0
    m1: float = 53.0
    m2: float = 53.0
    b1: float = 0.7
    b2: float = 0.75
    k: float = 10000.0
    c: float = 1000.0
    kt: float = 200000.0
    kR: float = 25000.0
    g: float = 9.81

    def __post_init__(self) -> None:
        _validate_all(self)

    @classmethod
    def from_ratio(cls, p: float, b: float = TRACK_WIDTH, **kwargs: float) -> VehicleParams:
        """Build a vehicle from the mass-centre ratio ``p = b1/b`` and track ``b``.

        Parameters
        ----------
        p : float
            mass-centre position ratio b1/b [-], strictly between 0 and 1.
        b : float
            track width b1 + b2 [m].
        **kwargs : float
            any other field of :class:`VehicleParams`.
        """
        p = check_real("p", p)
        b = check_real("b", b)
        shortest = FIELD_LIMITS["b1"][0]
        if not (p * b >= shortest and (1.0 - p) * b >= shortest):
            raise ValueError(f"`p` must keep the mass centre at least {shortest:g} m from each wheel "
                             f"(b1 = p b and b2 = (1 - p) b, b = {b:g} m), got {p!r}")
        return cls(b1=p * b, b2=(1.0 - p) * b, **kwargs)

    def with_ratio(self, p: float, b: float | None = None) -> VehicleParams:
        """Return a copy with the mass centre moved to ``p = b1/b`` (track kept unless given)."""
        other = VehicleParams.from_ratio(p, self.b if b is None else b)
        return replace(self, b1=other.b1, b2=other.b2)

    @property
    def b(self) -> float:
        """Track width b1 + b2 [m]."""
        return self.b1 + self.b2

    @property
    def p(self) -> float:
        """Mass-centre position ratio b1/b [-]."""
        return self.b1 / self.b

    @property
    def static_loads(self) -> tuple[float, float]:
        """Static tyre loads ``W1 = (m1 + m b2/b) g`` and ``W2 = (m2 + m b1/b) g`` [N]."""
        b = self.b
        return (
            (self.m1 + self.m * self.b2 / b) * self.g,
            (self.m2 + self.m * self.b1 / b) * self.g,
        )

    @property
    def static_compressions(self) -> tuple[float, float]:
        """Static tyre compressions ``x_T1, x_T2 = W_i / kt`` (eqs. 7-10) [m]."""
        w1, w2 = self.static_loads
        return (w1 / self.kt, w2 / self.kt)

    @property
    def x_T1(self) -> float:
        """Static compression of the left tyre [m]."""
        return self.static_compressions[0]

    @property
    def x_T2(self) -> float:
        """Static compression of the right tyre [m]."""
        return self.static_compressions[1]


def check_vehicle(vehicle: object) -> VehicleParams:
    """``vehicle`` if it is a :class:`VehicleParams`, else a ValueError naming it."""
    if not isinstance(vehicle, VehicleParams):
        raise ValueError(f"`vehicle` must be a VehicleParams, got {type(vehicle).__name__}")
    return vehicle


@dataclass(frozen=True)
class Road:
    """Harmonic road under each wheel: ``x_r1 = y01 sin(omega t)``, ``x_r2 = y02 sin(omega t - phase)``.

    Parameters
    ----------
    y01, y02 : float
        road amplitudes under the left and right wheel [m]; may be 0.
    omega : float
        excitation (angular) frequency [rad/s], > 0.
    phase : float
        how far the right track lags the left [rad], in [-2 pi, 2 pi]: 0 is
        the paper's in-phase road (pure bounce input for equal amplitudes),
        pi a pure roll input.
    """

    y01: float = 0.01
    y02: float = 0.01
    omega: float = 8.0
    phase: float = 0.0

    def __post_init__(self) -> None:
        _validate_all(self)

    @classmethod
    def equal(cls, y0: float, omega: float, phase: float = 0.0) -> Road:
        """The paper's default road: the same amplitude ``y0`` [m] under both wheels."""
        y0 = check_real("y0", y0)
        return cls(y01=y0, y02=y0, omega=omega, phase=phase)

    def wheel_phases(self, start: float = 0.0) -> tuple[float, float]:
        """Phases ``(start, start - phase)`` of the left and right road at t = 0 [rad]."""
        return (start, start - self.phase)

    @property
    def period(self) -> float:
        """Excitation period 2 pi / omega [s]."""
        return 2.0 * math.pi / self.omega


#: Table 1 of the paper.
TABLE1 = VehicleParams()
