"""Independent oracle: eqs. 1-12 of the paper integrated by scipy's DOP853.

Written from the paper's equations term by term -- it shares no code with
``halfcar.model`` or the exact solver -- and switched between contact modes by
``solve_ivp`` terminal events with a restart in each new mode.  Tight
tolerances make it accurate to ~1e-10; it is slow, which is why it lives here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

RTOL = 1e-12
ATOL = 1e-14
MAX_STEP = 1e-3  # [s]


@dataclass(frozen=True)
class Reference:
    t: np.ndarray  # (n,)
    y: np.ndarray  # (n, 8): x, phi, x1, x2 and rates
    events: list  # (t, wheel 1|2, "lift-off"|"touch-down")


def rhs_factory(v, y01, y02, omega, airborne, road=None):
    m, Ix, m1, m2, b1, b2 = v.m, v.Ix, v.m1, v.m2, v.b1, v.b2
    k, c, kt, kR, g = v.k, v.c, v.kt, v.kR, v.g
    b = b1 + b2
    W1 = (m1 + b2 / b * m) * g
    W2 = (m2 + m * b1 / b) * g

    def rhs(t, s):
        x, phi, x1, x2, xd, phid, x1d, x2d = s
        if road is None:
            xr1 = y01 * np.sin(omega * t)
            xr2 = y02 * np.sin(omega * t)
        else:
            xr1, xr2 = road(t)
        d1 = x - x1 + b1 * phi
        d2 = x - x2 - b2 * phi
        d1d = xd - x1d + b1 * phid
        d2d = xd - x2d - b2 * phid
        # eq. 1 and eq. 2
        xdd = -(c * d1d + c * d2d + k * d1 + k * d2) / m
        phidd = -(b1 * c * d1d - b2 * c * d2d + b1 * k * d1 - b2 * k * d2 + kR * phi) / Ix
        # eqs. 3-4 (contact) or 5-6 (airborne)
        tyre1 = W1 if airborne[0] else kt * (x1 - xr1)
        tyre2 = W2 if airborne[1] else kt * (x2 - xr2)
        x1dd = (c * d1d + k * d1 - tyre1) / m1
        x2dd = (c * d2d + k * d2 - tyre2) / m2
        return [xd, phid, x1d, x2d, xdd, phidd, x1dd, x2dd]

    return rhs, (W1 / kt, W2 / kt)


def default_max_step(v, omega):
    """The reference's default step cap [s]: ``MAX_STEP``, or 1/64 of the wheel-hop or road period."""
    hop = np.sqrt((v.k + v.kt) / min(v.m1, v.m2))  # fastest rate, bounded from above
    return min(MAX_STEP, 2 * np.pi / (64 * max(hop, omega)))


def reference(v, y01, y02, omega, t_end, samples, y_init=None, method="DOP853",
              rtol=RTOL, atol=ATOL, max_step=None):
    """Reference time response at ``samples`` equally spaced times on [0, t_end].

    ``max_step`` matters: solve_ivp sees an event only as a sign change
    between its own steps, and a large step can jump over a short contact
    (found here: DOP853 at rtol 1e-12 stepped over a 6.8 ms touch-down, and
    with a 1 ms cap still over a shorter one of a stiff-tyred light wheel).
    Default: ``MAX_STEP``, or 1/64 of the wheel-hop or road period if shorter.
    """
    if max_step is None:
        max_step = default_max_step(v, omega)
    t_eval = np.linspace(0.0, t_end, samples)
    state = np.zeros(8) if y_init is None else np.asarray(y_init, float)
    # A start on an orbit starts in the mode its gaps say (eqs. 7-10 at t = 0).
    _, x_T = rhs_factory(v, y01, y02, omega, (False, False))
    airborne = [bool(state[2 + i] - x_T[i] > 0.0 or (state[2 + i] - x_T[i] == 0.0 and
                                                      state[6 + i] - (y01, y02)[i] * omega > 0.0))
                for i in range(2)]
    t0 = 0.0
    ts, ys, events = [], [], []
    while True:
        rhs, xT = rhs_factory(v, y01, y02, omega, tuple(airborne))

        def gap_event(i, xT=xT):
            amp = (y01, y02)[i]

            def ev(t, s):
                return s[2 + i] - amp * np.sin(omega * t) - xT[i]

            ev.terminal = True
            ev.direction = -1.0 if airborne[i] else 1.0
            return ev

        mask = t_eval >= t0 if t0 == 0.0 else t_eval > t0
        sol = solve_ivp(rhs, (t0, t_end), state, method=method, rtol=rtol, atol=atol, max_step=max_step,
                        t_eval=t_eval[mask], events=[gap_event(0), gap_event(1)])
        if len(sol.t):
            ts.append(sol.t)
            ys.append(np.asarray(sol.y).T)
        if sol.status != 1:
            break
        # earliest terminal event
        te, wheel = min((sol.t_events[i][0], i) for i in range(2) if len(sol.t_events[i]))
        ye = sol.y_events[wheel][0]
        kind = "touch-down" if airborne[wheel] else "lift-off"
        events.append((te, wheel + 1, kind))
        airborne[wheel] = not airborne[wheel]
        t0, state = te, ye
    t = np.concatenate(ts)
    y = np.concatenate(ys)
    return Reference(t=t, y=y, events=events)


def reference_road(v, t_knots, r1_knots, r2_knots, t_end, samples, y_init=None, rtol=RTOL, atol=ATOL,
                   max_step=None, t_eval=None):
    """Reference response on a piecewise-linear road (linear between the knots, level after the last).

    Integrated segment by segment -- a restart at every knot, where the road's
    slope jumps -- with terminal events on the tyre gaps inside each segment.
    """
    if max_step is None:
        hop = np.sqrt((v.k + v.kt) / min(v.m1, v.m2))
        max_step = min(MAX_STEP, 2 * np.pi / (64 * hop))
    t_knots = np.asarray(t_knots, float)

    def road(t):
        return (np.interp(t, t_knots, r1_knots), np.interp(t, t_knots, r2_knots))

    _, x_T = rhs_factory(v, 0.0, 0.0, 1.0, (False, False))
    state = np.zeros(8) if y_init is None else np.asarray(y_init, float)
    airborne = [bool(state[2 + i] - road(0.0)[i] - x_T[i] > 0.0) for i in range(2)]
    t_eval = np.linspace(0.0, t_end, samples) if t_eval is None else np.asarray(t_eval, float)
    edges = np.unique(np.concatenate([[0.0], t_knots[(t_knots > 0) & (t_knots < t_end)], [t_end]]))
    ts, ys, events = [np.array([0.0])], [state[None]], []
    t0 = 0.0
    for t1 in edges[1:]:
        while t0 < t1:
            rhs, x_T = rhs_factory(v, 0.0, 0.0, 1.0, tuple(airborne), road)

            def gap_event(i, x_T=x_T, air=tuple(airborne)):
                def ev(t, s):
                    return s[2 + i] - road(t)[i] - x_T[i]

                ev.terminal = True
                ev.direction = -1.0 if air[i] else 1.0
                return ev

            inside = t_eval[(t_eval > t0) & (t_eval <= t1)]
            sol = solve_ivp(rhs, (t0, t1), state, method="DOP853", rtol=rtol, atol=atol, max_step=max_step,
                            t_eval=inside, events=[gap_event(0), gap_event(1)], dense_output=True)
            if len(sol.t):
                ts.append(sol.t)
                ys.append(np.asarray(sol.y).T)
            if sol.status != 1:
                state, t0 = np.asarray(sol.sol(t1)), t1
                break
            te, wheel = min((sol.t_events[i][0], i) for i in range(2) if len(sol.t_events[i]))
            events.append((te, wheel + 1, "touch-down" if airborne[wheel] else "lift-off"))
            airborne[wheel] = not airborne[wheel]
            t0, state = te, sol.y_events[wheel][0]
    return Reference(t=np.concatenate(ts), y=np.concatenate(ys), events=events)
