"""The time-stepping loop: exact steps, located switches, peaks, tangents (numba).

:func:`integrate` runs one road from a state at t = 0 through a list of
output times.  Full steps use the exact step matrix of the mode in force;
a step in which a gap may cross zero is cut at the located switch (partial
steps use the Taylor series of the same flow) and the mode flips.  The tyre
force is continuous at a switch (``kt x_Ti = W_i``), so the variational
equation has no jump there (saltation matrix = identity) and the kernel can
carry a tangent matrix (the monodromy of a periodic orbit) or a tangent
vector renormalised at each output time (Benettin's largest Lyapunov
exponent).

Calls.  The rare heavy work -- locating a switch, a partial step, closing
an output interval -- is out of line, to keep the step loop small.  numba
increfs and decrefs every array argument of such a call (two atomic
operations each: a quarter of the run time, measured); these functions
allocate nothing, so they are compiled without reference counting
(``_nrt=False``, a numba option, pinned with numba in requirements.txt).

Peaks: per tracked quantity -- ``|q_j|`` and the tyre extensions
``x_i - x_ri`` -- the segment holding the largest extremum (ranked by a
quintic Hermite estimate) is kept, and at every output time its extremum is
located exactly as the root of the rate polynomial.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .events import far_from_zero, locate_event, may_switch
from .roots import bracket_root, evaluate, hermite_hull, quintic_extremum
from .series import (
    KIND_HARMONIC,
    input_at,
    matrix_step,
    prepare,
    road_acceleration,
    road_coefficients,
    road_state,
    state_coefficients,
    step,
    taylor_advance,
    taylor_linear,
    vector_step,
)

#: Full steps between exact evaluations of a harmonic road's phase.
RESYNC = 32

STATUS_OK = 0
STATUS_EVENT_BUDGET = 1

#: Tangent propagation: none, a matrix (monodromy), a renormalised vector (Lyapunov).
TANGENT_NONE = 0
TANGENT_MATRIX = 1
TANGENT_VECTOR = 2

#: Columns of a peak candidate record: the segment's start state (8), input (p <= 4), length, mode.
_CAND_TAU = 12
_CAND_MODE = 13


@njit(cache=True, inline="always")
def _rate_row(RF, m, p, row, w, u):
    """Row ``row`` of the state rate A w + B u + b_const (``RF`` columns ``[b_const | B | A]``)."""
    s = RF[m, row]
    for c in range(p):
        s += RF[m, 8 * (1 + c) + row] * u[c]
    for j in range(8):
        s += RF[m, 8 * (1 + p + j) + row] * w[j]
    return s


@njit(cache=True, _nrt=False)
def _close_interval(kind, RF, RT, AT, W, fac, C, nt, pk, cand, peaks, stop_peaks, istop, wc, uc, fw, fu, coef, rc,
                    xs, fs, ds):
    """Close a stop interval: the exact extremum of each tracked quantity's best segment.

    Quantities 0-3 are ``|q_j|``; 4 and 5 the tyre extensions ``x_i - x_ri``
    (signed: their maximum).  ``pk[0]`` holds each quantity's best segment
    estimate, ``pk[1]`` the interval's sampled maximum, which is raised to
    the located extremum, written to ``stop_peaks[istop]`` (``|q_j|`` only)
    when that log exists, and folded into ``peaks``; the interval's records
    are reset.  ``cand[j]`` is the best segment (start state, input, length,
    mode); the rest are scratch.
    """
    p = W.shape[0]
    for j in range(6):
        if pk[0, j] > -np.inf:
            m = int(cand[j, _CAND_MODE])
            tau = cand[j, _CAND_TAU]
            for i in range(8):
                wc[i] = cand[j, i]
            for c in range(p):
                uc[c] = cand[j, 8 + c]
            for c in range(p):
                a = 0.0
                for d in range(p):
                    a += W[c, d] * uc[d]
                fu[c] = a
            for i in range(8):
                fw[i] = _rate_row(RF, m, p, i, wc, uc)
            row = j if j < 4 else j - 2
            state_coefficients(AT, RT, m, p, nt, row + 4, wc, fw, fu, coef)
            if j >= 4:  # the extension's rate: minus the road's, d/ds of its Taylor polynomial
                road_coefficients(kind, fac, C, j - 4, uc, nt, rc)
                for n in range(nt):
                    coef[n] -= (n + 1) * rc[n + 1]
            r_start, _, _ = evaluate(coef, nt, 0.0)
            s_star = bracket_root(coef, nt, 0, 0.0, tau, r_start < 0.0, 0.5 * tau, xs, fs, ds)
            state_coefficients(AT, RT, m, p, nt, row, wc, fw, fu, coef)
            if j >= 4:
                for n in range(nt + 1):
                    coef[n] -= rc[n]
            q_star, _, _ = evaluate(coef, nt, s_star)
            value = abs(q_star) if j < 4 else q_star
            if value > pk[1, j]:
                pk[1, j] = value
        if pk[1, j] > peaks[j]:
            peaks[j] = pk[1, j]
        if j < 4 and istop < stop_peaks.shape[0]:
            stop_peaks[istop, j] = pk[1, j]
        pk[1, j] = 0.0 if j < 4 else -np.inf
        pk[0, j] = -np.inf


@njit(cache=True, _nrt=False)
def _advance_tangent(tangent, RF, m, p, nt, tan, tau):
    """Carry the tangent matrix (column by column) or vector (column 0) over a partial step ``tau``."""
    n_cols = 8 if tangent == TANGENT_MATRIX else 1
    for c in range(n_cols):
        taylor_linear(RF, m, p, nt, tan, c, tau)


@njit(cache=True, _nrt=False)
def _partial(RF, W, m, p, nt, w0, u0, tau, out, yu, tu):
    """:func:`.series.taylor_advance` out of line: a partial step (rare next to full steps)."""
    taylor_advance(RF, W, m, p, nt, w0, u0, tau, out, yu, tu)


@njit(cache=True, inline="always")
def _keep(cand, j, w0, u0, p, dt, mode):
    for i in range(8):
        cand[j, i] = w0[i]
    for c in range(p):
        cand[j, 8 + c] = u0[c]
    cand[j, _CAND_TAU] = dt
    cand[j, _CAND_MODE] = mode


@njit(cache=True, nogil=True)
def integrate(kind, omega, SF, RF, RT, W, fac, AT, h, nt, C, breaks, ub, xT, w_init, mode0,
              t_window, stops, record, rec_w, rec_mode, ev_t, ev_wheel, ev_kind, ev_w,
              max_events, tangent, tan, lyap_from, lyap, peaks, stop_peaks, air, info):
    """Simulate one road from ``w_init`` at t = 0 to ``stops[-1]``, given its run data.

    Parameters
    ----------
    kind, omega : the input model (``KIND_HARMONIC`` with its frequency
        [rad/s], or ``KIND_RAMP``) -- see :mod:`.series`.
    SF, RF, RT, W, fac : the run data from :func:`.series.prepare` for step ``h`` [s].
    AT : (4, 8, 8, nt) ``AT[m, row, j, n] = (A_m^n / (n + 1)!)[row, j]``; ``nt`` the Taylor order.
    C : (2, p) the road under wheel i is ``C[i] . u``.
    breaks, ub : segment start times (K,) and the input state at each (K, p)
        of a ramp road (``breaks[0] = 0``); unused for a harmonic road.
    xT : (2,) static tyre compressions [m].
    w_init, mode0 : (8,) initial [q, q'] and the contact mode it is in.
    t_window : start of the statistics window [s].
    stops : increasing output times; the last ends the run.
    record : whether to fill ``rec_w`` (len(stops)+1, 8) and ``rec_mode``.
    ev_t, ev_wheel, ev_kind, ev_w : event log (time, 0/1, +1 lift-off / -1
        touch-down, state [q, q'] at the switch), filled up to its length.
    max_events : event budget; exceeding it stops the run with a status.
    tangent, tan : TANGENT_NONE, TANGENT_MATRIX (``tan`` (8, 8) is carried:
        ``tan <- dw(t)/dw(0) tan``) or TANGENT_VECTOR (column 0 of ``tan``
        is carried and renormalised at every stop).
    lyap_from, lyap : stops with index >= ``lyap_from`` add ``log |v|`` to
        ``lyap[0]`` and their elapsed time to ``lyap[1]`` (vector mode).
    peaks, air : (6,), (2,) outputs: max |q_j| (0-3) and max tyre extension
        ``x_i - x_ri`` (4, 5) in the window; airborne time in the window.
    stop_peaks : (len(stops), 4) or (0, 4): max |q_j| over the windowed part of
        each interval between stops (e.g. each road period of an orbit).
    info : (3,) int outputs: status, steps taken, events.
    """
    p = C.shape[1]
    n_stops = stops.shape[0]
    n_breaks = breaks.shape[0]
    t_end = stops[n_stops - 1]
    tol_t = 1e-13 * max(1.0, t_end)
    scale = max(xT[0], xT[1])
    if kind == KIND_HARMONIC:
        for wheel in range(2):
            scale = max(scale, abs(C[wheel, 0]) + abs(C[wheel, 1]))
    else:
        for k in range(n_breaks):
            scale = max(scale, max(abs(ub[k, 0]), abs(ub[k, 1])))
    gap_tol = 1e-13 * scale
    w0 = np.empty(8)
    w1 = np.empty(8)
    u0 = np.empty(p)
    u1 = np.empty(p)
    yu = np.empty(p)
    tu = np.empty(p)
    wc = np.empty(8)
    uc = np.empty(p)
    fw = np.empty(8)
    fu = np.empty(p)
    coef = np.empty(nt + 1)
    rc = np.empty(nt + 1)
    xs = np.empty(8)
    fs = np.empty(8)
    ds = np.empty(8)
    flags = np.zeros(2, np.int64)
    ends = np.empty((2, 4))
    tmat = np.empty((8, 8))
    pk = np.empty((2, 6))
    cand = np.zeros((6, 14))
    for j in range(6):
        pk[0, j] = -np.inf
        pk[1, j] = 0.0 if j < 4 else -np.inf
    for j in range(4):
        peaks[j] = 0.0
    peaks[4] = -np.inf
    peaks[5] = -np.inf
    air[0] = 0.0
    air[1] = 0.0
    lyap[0] = 0.0
    lyap[1] = 0.0
    t_lyap = 0.0

    mode = mode0
    t = 0.0
    seg = 0
    next_break = breaks[1] if n_breaks > 1 else np.inf
    input_at(kind, omega, breaks, ub, seg, 0.0, u0)
    rd0 = np.empty(2)
    rr0 = np.empty(2)
    rd1 = np.empty(2)
    rr1 = np.empty(2)
    road_state(kind, omega, C, u0, rd0, rr0)
    for i in range(8):
        w0[i] = w_init[i]
    if record:
        for i in range(8):
            rec_w[0, i] = w0[i]
        rec_mode[0] = mode
    c_h = math.cos(omega * h)
    s_h = math.sin(omega * h)
    anchor = 0.0
    k = 0
    istop = 0
    n_steps = 0
    n_events = 0
    status = STATUS_OK
    while istop < n_stops:
        stop = stops[istop]
        bound = min(stop, next_break)
        t_grid = anchor + (k + 1) * h
        at_bound = t_grid >= bound - tol_t
        target = bound if at_bound else t_grid
        tau = target - t
        full = abs(tau - h) <= tol_t
        if full:
            step(SF, mode, p, w0, u0, w1)
        else:
            _partial(RF, W, mode, p, nt, w0, u0, tau, w1, yu, tu)
        if kind == KIND_HARMONIC and full and k % RESYNC != RESYNC - 1:
            # Advance the phase by the rotation through omega h; an exact
            # sin/cos every RESYNC steps bounds the drift to ~1e-15.
            u1[0] = u0[0] * c_h + u0[1] * s_h
            u1[1] = u0[1] * c_h - u0[0] * s_h
        else:
            input_at(kind, omega, breaks, ub, seg, target, u1)
        road_state(kind, omega, C, u1, rd1, rr1)

        flagged = False
        if tau > 0.0:
            for wheel in range(2):
                row = 2 + wheel
                airborne = (mode >> wheel) & 1
                g1 = w1[row] - rd1[wheel] - xT[wheel]
                gd0 = w0[row + 4] - rr0[wheel]
                gd1 = w1[row + 4] - rr1[wheel]
                flag = may_switch(airborne, g1, gd0, gd1, gap_tol)
                if flag != 0:
                    g0 = w0[row] - rd0[wheel] - xT[wheel]
                    if flag == 2 and far_from_zero(airborne, g0, gd0, g1, gd1, tau,
                                                   _rate_row(RF, mode, p, row + 4, w0, u0)
                                                   - road_acceleration(kind, omega, C, wheel, u0),
                                                   _rate_row(RF, mode, p, row + 4, w1, u1)
                                                   - road_acceleration(kind, omega, C, wheel, u1)):
                        flag = 0
                    else:
                        ends[wheel, 0] = g0
                        ends[wheel, 1] = g1
                        ends[wheel, 2] = gd0
                        ends[wheel, 3] = gd1
                        flagged = True
                flags[wheel] = flag
        wheel_first = -1
        if flagged:
            s_first, wheel_first = locate_event(kind, mode, flags, ends, RF, AT, RT, W, fac, C, xT, nt, tau,
                                                w0, u0, coef, fw, fu, rc, xs, fs, ds, gap_tol)
            if wheel_first >= 0:
                _partial(RF, W, mode, p, nt, w0, u0, s_first, w1, yu, tu)
                target = t + s_first
                input_at(kind, omega, breaks, ub, seg, target, u1)
                road_state(kind, omega, C, u1, rd1, rr1)
        dt = target - t
        if tangent != TANGENT_NONE:
            if wheel_first < 0 and full:
                if tangent == TANGENT_MATRIX:
                    matrix_step(SF, mode, tan, tmat)
                else:
                    vector_step(SF, mode, tan, tmat)
            else:
                _advance_tangent(tangent, RF, mode, p, nt, tan, dt)

        if t >= t_window - tol_t:
            for wheel in range(2):
                if (mode >> wheel) & 1:
                    air[wheel] += dt
            for j in range(4):
                q = max(abs(w0[j]), abs(w1[j]))
                if q > pk[1, j]:
                    pk[1, j] = q
                va = w0[4 + j]
                vb = w1[4 + j]
                if va * vb < 0.0:
                    a0 = _rate_row(RF, mode, p, 4 + j, w0, u0)
                    a1 = _rate_row(RF, mode, p, 4 + j, w1, u1)
                    lo, hi = hermite_hull(w0[j], va, a0, w1[j], vb, a1, dt)
                    if max(hi, -lo) > pk[0, j]:
                        est = abs(quintic_extremum(w0[j], va, a0, w1[j], vb, a1, dt))
                        if est > pk[0, j]:
                            pk[0, j] = est
                            _keep(cand, j, w0, u0, p, dt, mode)
            for wheel in range(2):
                j = 4 + wheel
                e0 = w0[2 + wheel] - rd0[wheel]
                e1 = w1[2 + wheel] - rd1[wheel]
                q = max(e0, e1)
                if q > pk[1, j]:
                    pk[1, j] = q
                r0 = w0[6 + wheel] - rr0[wheel]
                r1 = w1[6 + wheel] - rr1[wheel]
                if r0 > 0.0 and r1 < 0.0:
                    a0 = _rate_row(RF, mode, p, 6 + wheel, w0, u0) - road_acceleration(kind, omega, C, wheel, u0)
                    a1 = _rate_row(RF, mode, p, 6 + wheel, w1, u1) - road_acceleration(kind, omega, C, wheel, u1)
                    lo, hi = hermite_hull(e0, r0, a0, e1, r1, a1, dt)
                    if hi > pk[0, j]:
                        est = quintic_extremum(e0, r0, a0, e1, r1, a1, dt)
                        if est > pk[0, j]:
                            pk[0, j] = est
                            _keep(cand, j, w0, u0, p, dt, mode)
        n_steps += 1

        if wheel_first >= 0:
            event_kind = 1 if ((mode >> wheel_first) & 1) == 0 else -1
            if n_events < ev_t.shape[0]:
                ev_t[n_events] = target
                ev_wheel[n_events] = wheel_first
                ev_kind[n_events] = event_kind
                for i in range(8):
                    ev_w[n_events, i] = w1[i]
            n_events += 1
            if n_events > max_events:
                status = STATUS_EVENT_BUDGET
                break
            mode ^= 1 << wheel_first
            anchor = target
            k = 0
        elif full and not at_bound:
            k += 1
        else:
            anchor = target
            k = 0
        t = target
        for i in range(8):
            w0[i] = w1[i]
        if wheel_first < 0 and at_bound and next_break <= target + tol_t:
            # A ramp road's next segment: its sample's values, exactly.
            seg += 1
            next_break = breaks[seg + 1] if seg + 1 < n_breaks else np.inf
            input_at(kind, omega, breaks, ub, seg, target, u1)
            road_state(kind, omega, C, u1, rd1, rr1)
        for c in range(p):
            u0[c] = u1[c]
        for wheel in range(2):
            rd0[wheel] = rd1[wheel]
            rr0[wheel] = rr1[wheel]
        if wheel_first < 0 and at_bound and stop <= target + tol_t:
            _close_interval(kind, RF, RT, AT, W, fac, C, nt, pk, cand, peaks, stop_peaks, istop, wc, uc, fw, fu, coef, rc,
                            xs, fs, ds)
            istop += 1
            if record:
                for i in range(8):
                    rec_w[istop, i] = w1[i]
                rec_mode[istop] = mode
            if tangent == TANGENT_VECTOR:
                norm = 0.0
                for i in range(8):
                    norm += tan[i, 0] * tan[i, 0]
                norm = math.sqrt(norm)
                if istop - 1 >= lyap_from:
                    lyap[0] += math.log(norm)
                    lyap[1] += t - t_lyap
                for i in range(8):
                    tan[i, 0] /= norm
                t_lyap = t

    info[0] = status
    info[1] = n_steps
    info[2] = n_events


@njit(cache=True, nogil=True)
def run(kind, omega, A, B, bc, E, cE, level, h, nt, AT, C, breaks, ub, xT, w_init, mode0,
        t_window, stops, record, rec_w, rec_mode, ev_t, ev_wheel, ev_kind, ev_w,
        max_events, tangent, tan, lyap_from, lyap, peaks, stop_peaks, air, info):
    """:func:`integrate`, with the road's run data prepared first (one call per run).

    ``A, B, bc`` (4, 8, 8), (4, 8, p), (4, 8): the mode systems
    ``w' = A w + B u + bc``; ``E, cE`` (4, L, 8, 8), (4, L, 8): the exact
    propagators of ``w' = A w + bc``, ``level`` selecting the one for ``h``.
    """
    SF, RF, RT, W, fac = prepare(kind, omega, A, B, bc, E, cE, level, h, nt)
    integrate(kind, omega, SF, RF, RT, W, fac, AT, h, nt, C, breaks, ub, xT, w_init, mode0,
              t_window, stops, record, rec_w, rec_mode, ev_t, ev_wheel, ev_kind, ev_w,
              max_events, tangent, tan, lyap_from, lyap, peaks, stop_peaks, air, info)


@njit(cache=True, inline="always")
def contact_mode(kind, omega, w, C, u0, xT):
    """The contact mode of state ``w`` at t = 0 from its tyre gaps (see ``flow.contact_mode``)."""
    road = np.empty(2)
    road_rate = np.empty(2)
    road_state(kind, omega, C, u0, road, road_rate)
    mode = 0
    for wheel in range(2):
        gap = w[2 + wheel] - road[wheel] - xT[wheel]
        tol = 1e-13 * max(xT[wheel], abs(road[wheel]) + abs(C[wheel, 0]) + abs(C[wheel, 1]))
        if gap > tol or (abs(gap) <= tol and w[6 + wheel] - road_rate[wheel] > 0.0):
            mode |= 1 << wheel
    return mode
