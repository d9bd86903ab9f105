"""Driving over a road profile: exact lift-off on a piecewise-linear road.

Between two road samples the input under each wheel is linear in time (a
first-order hold), so inside each contact mode the motion is still exactly
solvable: the road's input state ``[r1, r2, r1', r2']`` is propagated with the
state by the same matrix exponential, reset to the next sample's values at
every sample time (see :mod:`halfcar._kernels`).  Lift-off and touch-down
are located as on the harmonic road; no step-size control is involved.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from numpy.typing import ArrayLike

from . import _kernels
from .flow import ExactFlow, build_flow, check_kinematic, check_state, single_threaded_blas
from .model import fastest_rate, mode_systems, ramp_forcing, static_state
from .params import VehicleParams, check_real
from .roads import SPEED_BOX, RoadProfile
from .solver import (
    DEFAULT_OPTIONS,
    MAX_SAMPLES,
    MAX_T_END,
    BudgetError,
    DrivenProfile,
    Event,
    SolverOptions,
    TimeResponse,
    check_inputs,
)

__all__ = ["MIN_SAMPLE_RATE", "drive"]

#: Fewest output samples per second of a drive by default [Hz]: the ride metrics' time base
#: (the ISO 2631 weightings reach 100 Hz).
MIN_SAMPLE_RATE = 250.0


def _steps(driven: DrivenProfile, rate: float, options: SolverOptions, sample_rate: float | None,
           t_end: float | None) -> tuple[float, float]:
    """The step [s] and the output rate [Hz] of a drive over ``[0, t_end]`` (None: the whole road).

    On a uniformly sampled road, without an asked rate, the outputs are a
    whole number of per road sample (at least MIN_SAMPLE_RATE per second) and
    the step a whole number per output: every step is a full, precomputed one.
    On an uneven road, or to a ``t_end`` of its own, the outputs are at least
    MIN_SAMPLE_RATE per second and a whole number over the drive, so that they
    are equally spaced to its end.
    """
    p = driven.profile
    h_max = 2.0 * math.pi / (options.steps_per_period * rate)
    if not p.uniform:
        h, out_rate = h_max, MIN_SAMPLE_RATE if sample_rate is None else sample_rate
    else:
        segment = float(p.distance[1] - p.distance[0]) / driven.metres_per_second
        if sample_rate is not None:
            return float(segment / math.ceil(segment / h_max * (1 - 1e-12))), sample_rate
        per_segment = math.ceil(segment * MIN_SAMPLE_RATE - 1e-9)
        steps_per_output = math.ceil(segment / per_segment / h_max * (1 - 1e-12))
        h, out_rate = segment / (per_segment * steps_per_output), per_segment / segment
    if sample_rate is None and not (p.uniform and t_end is None):
        end = driven.duration if t_end is None else t_end
        out_rate = math.ceil(end * out_rate - 1e-9) / end
    return h, out_rate


def _ramp_flow(vehicle: VehicleParams, driven: DrivenProfile, options: SolverOptions,
               sample_rate: float | None, t_end: float | None) -> tuple[ExactFlow, float, float]:
    systems = mode_systems(vehicle, 0.0, 0.0)
    rate = fastest_rate(systems)
    p = driven.profile
    v = driven.metres_per_second
    segment = np.diff(p.distance) / v
    h, out_rate = _steps(driven, rate, options, sample_rate, t_end)
    flow = build_flow(vehicle, 0.0, 0.0, np.array([h]), systems=systems)
    B, C = ramp_forcing(vehicle)
    check_kinematic(flow.systems.A, B, flow.systems.b_const)
    breaks = p.distance[:-1] / v
    slopes_l = np.diff(p.left) / segment
    slopes_r = np.diff(p.right) / segment
    ub = np.column_stack([p.left[:-1], p.right[:-1], slopes_l, slopes_r])
    # After the last sample the road stays level at its last height.
    breaks = np.append(breaks, p.distance[-1] / v)
    ub = np.vstack([ub, [p.left[-1], p.right[-1], 0.0, 0.0]])
    ramp = replace(flow, forcing=np.ascontiguousarray(B), kind=_kernels.KIND_RAMP, C=C,
                   breaks=np.ascontiguousarray(breaks), ub=np.ascontiguousarray(ub))
    return ramp, h, out_rate


@single_threaded_blas
def drive(
    vehicle: VehicleParams,
    profile: RoadProfile,
    speed: float,
    *,
    t_end: float | None = None,
    sample_rate: float | None = None,
    initial: str | ArrayLike = "static",
    options: SolverOptions = DEFAULT_OPTIONS,
) -> TimeResponse:
    """Time response driving over ``profile`` at a constant ``speed``.

    Parameters
    ----------
    vehicle : VehicleParams
    profile : RoadProfile
    speed : float
        vehicle speed [km/h], (0, 500].
    t_end : float, optional
        duration [s]; default: the time to drive the whole profile.
    sample_rate : float, optional
        output samples per second [Hz], (0, 1e5].  Default: a whole number
        of samples per road sample, at least 250 per second (every step is
        then a full one: the fastest run); on an unevenly sampled road or
        with a ``t_end`` of its own, at least 250 per second and a whole
        number over the drive (equally spaced to its end).
    initial : {"static"} or array_like, shape (8,)
        static equilibrium at rest on the road's first heights, or a state
        ``[q, q_dot]`` [m, rad, m/s, rad/s].
    options : SolverOptions

    Returns
    -------
    TimeResponse
        with ``road`` a :class:`~halfcar.solver.DrivenProfile`; ``xr`` is the
        road under each wheel at the samples.

    Raises
    ------
    ValueError
        bad arguments; :class:`~halfcar.solver.BudgetError` over the step or
        event budget.
    """
    check_inputs(vehicle, options)
    if not isinstance(profile, RoadProfile):
        raise ValueError(f"`profile` must be a RoadProfile, got {type(profile).__name__}")
    speed = check_real("speed", speed, SPEED_BOX)
    driven = DrivenProfile(profile=profile, speed=speed)
    if t_end is not None:
        t_end = check_real("t_end", t_end, (0.0, False, MAX_T_END, True, "s"))
    asked_end = t_end
    t_end = driven.duration if t_end is None else t_end
    if t_end > MAX_T_END:
        raise ValueError(f"the drive takes {t_end:.4g} s, over the limit of {MAX_T_END:g} s; drive faster "
                         "or give a shorter `t_end`")
    if sample_rate is not None:
        sample_rate = check_real("sample_rate", sample_rate, (0.0, False, 1e5, True, "Hz"))
    flow, h, sample_rate = _ramp_flow(vehicle, driven, options, sample_rate, asked_end)
    samples = math.floor(t_end * sample_rate + 1e-6) + 1
    if samples > MAX_SAMPLES:
        raise ValueError(f"the drive needs {samples} output samples ({t_end:.4g} s at `sample_rate` = "
                         f"{sample_rate:g} Hz), over the limit of {MAX_SAMPLES}")
    n_steps = t_end / h + profile.distance.size
    if n_steps > options.max_steps:
        raise BudgetError(
            f"the drive needs about {n_steps:.3g} steps of {h:.3g} s ({t_end:.4g} s of road; the car's "
            f"fastest mode and the profile's samples set the step), over the budget of {options.max_steps}")
    if isinstance(initial, str):
        if initial != "static":
            raise ValueError(f"`initial` must be 'static' or 8 numbers, got {initial!r}")
        w0 = static_state(vehicle, profile.left[0], profile.right[0])
        label = "static"
    else:
        w0 = check_state(initial)
        label = "state"
    stops = np.arange(1, samples) / sample_rate
    if samples < 2 or stops[-1] < t_end - 1e-9 * t_end:
        stops = np.append(stops, t_end)
    cap = min(options.max_events, 10 * int(n_steps) + 16)
    out = flow.run(0.0, 0, w0, stops, record=True, events=cap, max_events=options.max_events)
    if out.status == _kernels.STATUS_EVENT_BUDGET:
        raise BudgetError(f"more than {options.max_events} lift-off/touch-down events: budget exceeded")
    t = np.concatenate(([0.0], stops))
    events = tuple(
        Event(float(te), int(wheel) + 1, "lift-off" if kind > 0 else "touch-down")
        for te, wheel, kind in zip(out.event_t, out.event_wheel, out.event_kind, strict=True)
    )
    airborne = np.column_stack(((out.modes & 1) != 0, (out.modes & 2) != 0))
    return TimeResponse(t=t, q=out.states[:, :4].copy(), q_dot=out.states[:, 4:].copy(), xr=driven.at(t),
                        airborne=airborne, events=events, event_states=out.event_states.copy(),
                        n_steps=out.n_steps, vehicle=vehicle, road=driven, initial=label)
