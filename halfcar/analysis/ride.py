"""Ride and road-holding metrics of a time response: what an engineer compares designs on.

* **tyre force** per wheel, ``F_i = W_i - kt (x_i - x_ri)`` on the road and 0
  in the air [N]; its minimum; the dynamic load coefficient
  ``DLC = std(F_i) / W_i``; the airborne fraction and the longest airborne
  interval (from the located events);
* **suspension travel** per side, ``d1 = x - x1 + b1 phi``, ``d2 = x - x2 - b2 phi``
  (extension positive, from static) [m]: maximum and RMS, and the fraction of
  time beyond a rattle-space limit;
* **body acceleration**: vertical ``x''`` [m/s^2] and roll ``phi''`` [rad/s^2],
  RMS and ISO 2631-1 frequency-weighted RMS (``Wk`` vertical, ``We``
  rotational), and the vertical vibration dose value ``VDV`` [m/s^1.75].

Accelerations are the exact rates of the contact mode in force at each
sample (no differentiation of sampled data); the response must be sampled
at equal intervals for the weightings.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..model import mode_systems, ramp_forcing
from ..params import Road, check_real
from ..solver import DrivenProfile, TimeResponse
from .weighting import vdv, weighted, weighted_rms

__all__ = ["RideMetrics", "accelerations", "ride_metrics", "suspension_travel", "tyre_forces"]

#: Metric names, units and one-line definitions (for tables, the CLI and the dashboard).
METRICS: dict[str, tuple[str, str]] = {
    "rms_body_acc": ("m/s²", "RMS of the body's vertical acceleration at the mass centre"),
    "weighted_rms_body_acc": ("m/s²", "the same, ISO 2631-1 Wk weighted (what a seated person feels)"),
    "rms_roll_acc": ("rad/s²", "RMS of the body's roll acceleration"),
    "weighted_rms_roll_acc": ("rad/s²", "the same, ISO 2631-1 We (rotational) weighted"),
    "vdv_body": ("m/s^1.75", "vibration dose value of the Wk-weighted vertical acceleration "
                             "(shocks count more)"),
    "dlc": ("-", "dynamic load coefficient: std of the tyre force over the static load, per wheel"),
    "min_tyre_force": ("N", "smallest tyre force per wheel; 0 when the wheel leaves the road"),
    "airborne_fraction": ("-", "fraction of the time each wheel is in the air"),
    "longest_airborne": ("s", "longest single flight of each wheel"),
    "max_travel": ("m", "largest suspension deflection from static, per side"),
    "rms_travel": ("m", "RMS suspension deflection from static, per side"),
    "travel_exceeded": ("-", "fraction of the time the deflection is beyond the rattle-space limit, "
                             "per side"),
}


def _sample_rate(resp: TimeResponse) -> float:
    dt = np.diff(resp.t)
    if dt.size == 0 or np.ptp(dt) > 1e-6 * dt.mean():
        raise ValueError("ride metrics need a time response sampled at equal intervals")
    return float(1.0 / dt.mean())


def accelerations(resp: TimeResponse) -> NDArray[np.float64]:
    """Exact ``q''`` at every sample [m/s^2, rad/s^2], shape (n, 4): the rates of the mode in force."""
    v = resp.vehicle
    states = np.column_stack([resp.q, resp.q_dot])
    modes = resp.airborne[:, 0].astype(np.int64) + 2 * resp.airborne[:, 1].astype(np.int64)
    road = resp.road
    if isinstance(road, Road):
        systems = mode_systems(v, road.y01, road.y02, *road.wheel_phases(resp.road_phase))
        th = road.omega * resp.t
        forcing = (systems.b_sin[modes] * np.sin(th)[:, None] + systems.b_cos[modes] * np.cos(th)[:, None])
    elif isinstance(road, DrivenProfile):
        systems = mode_systems(v, 0.0, 0.0)
        B, _ = ramp_forcing(v)
        forcing = np.zeros((modes.size, 8))
        for wheel in range(2):  # a wheel on the road feels kt r / m
            forcing[:, 6 + wheel] = B[modes, 6 + wheel, wheel] * resp.xr[:, wheel]
    else:
        raise TypeError(f"unknown road {type(road).__name__}")
    rates = forcing + systems.b_const[modes]
    for m in np.unique(modes):  # one matrix product per contact mode
        rows = modes == m
        rates[rows] += states[rows] @ systems.A[m].T
    return rates[:, 4:]


def tyre_forces(resp: TimeResponse) -> NDArray[np.float64]:
    """Tyre force per wheel at every sample [N], shape (n, 2): ``W_i - kt (x_i - x_ri)``, 0 in the air."""
    v = resp.vehicle
    loads = np.array(v.static_loads)
    force = loads[None, :] - v.kt * (resp.q[:, 2:4] - resp.xr)
    return np.where(resp.airborne, 0.0, np.maximum(force, 0.0))


def suspension_travel(resp: TimeResponse) -> NDArray[np.float64]:
    """Suspension deflection from static per side [m], shape (n, 2): ``x - x_i -+ b_i phi`` (extension +)."""
    v = resp.vehicle
    x, phi, x1, x2 = resp.q.T
    return np.column_stack([x - x1 + v.b1 * phi, x - x2 - v.b2 * phi])


@dataclass(frozen=True)
class RideMetrics:
    """Ride and road-holding metrics of one time response (see the module docstring for definitions).

    Attributes
    ----------
    rms_body_acc, weighted_rms_body_acc : float
        [m/s^2].
    rms_roll_acc, weighted_rms_roll_acc : float
        [rad/s^2].
    vdv_body : float
        [m/s^1.75].
    dlc : ndarray, shape (2,)
        [-], left and right.
    min_tyre_force : ndarray, shape (2,)
        [N].
    airborne_fraction : ndarray, shape (2,)
        [-].
    longest_airborne : ndarray, shape (2,)
        [s].
    max_travel, rms_travel : ndarray, shape (2,)
        [m].
    rattle_space : float
        the travel limit the exceedance is counted against [m] (inf: none).
    travel_exceeded : ndarray, shape (2,)
        fraction of the time beyond it [-].
    duration : float
        the time the metrics are taken over [s].
    """

    rms_body_acc: float
    weighted_rms_body_acc: float
    rms_roll_acc: float
    weighted_rms_roll_acc: float
    vdv_body: float
    dlc: NDArray[np.float64]
    min_tyre_force: NDArray[np.float64]
    airborne_fraction: NDArray[np.float64]
    longest_airborne: NDArray[np.float64]
    max_travel: NDArray[np.float64]
    rms_travel: NDArray[np.float64]
    rattle_space: float
    travel_exceeded: NDArray[np.float64]
    duration: float

    def as_dict(self) -> dict[str, float | list[float]]:
        """Plain numbers, keyed as :data:`METRICS` (pairs as [left, right])."""
        out: dict[str, float | list[float]] = {}
        for name in METRICS:
            value = getattr(self, name)
            out[name] = [float(x) for x in value] if isinstance(value, np.ndarray) else float(value)
        return out


def ride_metrics(resp: TimeResponse, *, rattle_space: float = np.inf, t_from: float = 0.0) -> RideMetrics:
    """The ride and road-holding metrics of ``resp`` over ``[t_from, t_end]``.

    Parameters
    ----------
    resp : TimeResponse
        sampled at equal intervals (a drive, or a simulate).
    rattle_space : float
        suspension travel limit [m] for :attr:`RideMetrics.travel_exceeded`; inf for none.
    t_from : float
        start of the window [s] (e.g. after a transient).
    """
    rattle = float(rattle_space) if rattle_space == np.inf else check_real(
        "rattle_space", rattle_space, (0.0, False, 10.0, True, "m"))
    t_end = float(resp.t[-1])
    t_from = check_real("t_from", t_from, (0.0, True, t_end, False, "s"))
    fs = _sample_rate(resp)
    window = resp.t >= t_from - 1e-12
    acc = accelerations(resp)[window]
    forces = tyre_forces(resp)[window]
    travel = suspension_travel(resp)[window]
    loads = np.array(resp.vehicle.static_loads)
    body_w = weighted(acc[:, 0], fs, "Wk")
    longest = np.array([max((b - max(a, t_from) for a, b in resp.airborne_intervals(w) if b > t_from),
                            default=0.0) for w in (1, 2)])
    return RideMetrics(
        rms_body_acc=float(np.sqrt(np.mean(acc[:, 0] ** 2))),
        weighted_rms_body_acc=float(np.sqrt(np.mean(body_w**2))),
        rms_roll_acc=float(np.sqrt(np.mean(acc[:, 1] ** 2))),
        weighted_rms_roll_acc=weighted_rms(acc[:, 1], fs, "We"),
        vdv_body=vdv(body_w, fs),
        dlc=forces.std(axis=0) / loads,
        min_tyre_force=forces.min(axis=0),
        airborne_fraction=np.array([resp.airborne_fraction(w, t_from) for w in (1, 2)]),
        longest_airborne=longest,
        max_travel=np.abs(travel).max(axis=0),
        rms_travel=np.sqrt(np.mean(travel**2, axis=0)),
        rattle_space=rattle,
        travel_exceeded=(np.abs(travel) > rattle).mean(axis=0),
        duration=t_end - t_from,
    )
