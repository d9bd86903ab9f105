"""Compiled hot loops of the piecewise-linear solver (numba), and nothing else.

State inside a contact mode.  With ``w = [q, q']`` and the mode's system
``w' = A w + b_sin sin(wt) + b_const``, the harmonic particular solution
``w_h(t) = XR sin(wt) + XI cos(wt)``, ``XR + i XI = (i w I - A)^-1 b_sin``, is
known in closed form, so the deviation ``e = w - w_h`` obeys the autonomous
affine system ``e' = A e + b_const`` and is propagated *exactly* by

    e(t + h) = E(h) e(t) + cE(h),   [E cE; 0 1] = expm([A b_const; 0 0] h).

The exponentials depend on the mode and the step only -- not on the
frequency -- so a whole sweep needs a handful of them.  Partial steps (up to
a lift-off, or up to an output time) use the Taylor series of the same flow,
which converges to machine precision because every step is shorter than
``2 pi / (N rho)`` with ``rho`` the fastest eigenvalue modulus of any mode.

Events.  The tyre gap ``g_i = x_i - y0i sin(wt) - x_Ti`` is a linear
functional of the state, so inside a step it is a polynomial (the Taylor
series of ``e``) plus a sinusoid, with exact derivatives.  A sign change at
the step ends, or a local extremum of the gap that crosses zero between them
(found as the root of ``g'``), is located by a safeguarded Newton iteration
on that function to ``ROOT_TOL`` seconds, and the state is moved there.

Peaks.  Per coordinate the segment holding the largest extremum (ranked by a
quintic Hermite estimate from ``q, q', q''`` at the segment ends) is kept and,
at the end, its extremum is located exactly as the root of ``q'``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

#: Absolute tolerance on located event and extremum times [s].
ROOT_TOL = 1e-12

#: Full steps between exact evaluations of the forcing phase.
RESYNC = 32

STATUS_OK = 0
STATUS_EVENT_BUDGET = 1


@njit(cache=True, inline="always")
def _step(E, cE, mode, level, vec, out):
    """out = E[mode, level] @ vec + cE[mode, level].

    Helpers index the stacked arrays directly: a view (``E[mode]``) in a hot
    loop costs an atomic reference count, which threads contend for.
    """
    for i in range(8):
        s = cE[mode, level, i]
        for j in range(8):
            s += E[mode, level, i, j] * vec[j]
        out[i] = s


@njit(cache=True, inline="always")
def _flow_rate(A, bc, mode, vec, out):
    """out = A[mode] @ vec + bc[mode], the rate of the constant-input flow."""
    for i in range(8):
        s = bc[mode, i]
        for j in range(8):
            s += A[mode, i, j] * vec[j]
        out[i] = s


@njit(cache=True, inline="always")
def _harmonic_into(XR, XI, mode, sn, cs, out):
    for i in range(8):
        out[i] = XR[mode, i] * sn + XI[mode, i] * cs


@njit(cache=True, inline="always")
def _acceleration(A, bs, bc, mode, w, sn, row):
    """Row ``row`` of w' = A w + b_sin sin(wt) + b_const in ``mode``."""
    s = bs[mode, row] * sn + bc[mode, row]
    for j in range(8):
        s += A[mode, row, j] * w[j]
    return s


@njit(cache=True, inline="always")
def _taylor_advance(A, bc, mode, nt, e0, tau, out, f0, y, tmp):
    """out = e(tau) for e' = A e + b_const: e0 + tau * phi1(tau A) (A e0 + b_const)."""
    _flow_rate(A, bc, mode, e0, f0)
    for i in range(8):
        y[i] = f0[i]
    for n in range(nt, 1, -1):
        for i in range(8):
            s = 0.0
            for j in range(8):
                s += A[mode, i, j] * y[j]
            tmp[i] = s
        r = tau / n
        for i in range(8):
            y[i] = f0[i] + r * tmp[i]
    for i in range(8):
        out[i] = e0[i] + tau * y[i]


@njit(cache=True, inline="always")
def _coefficients(Apow, mode, nt, row, e0, f0, coef):
    """Taylor coefficients in s of e_row(s) given f0 = A e0 + b_const."""
    coef[0] = e0[row]
    for n in range(nt):
        s = 0.0
        for j in range(8):
            s += Apow[mode, n, row, j] * f0[j]
        coef[n + 1] = s


@njit(cache=True, inline="always")
def _evaluate(coef, nt, s, alpha, beta, omega, t0, const):
    """Value, first and second derivative of poly(s) + alpha sin + beta cos + const."""
    p = coef[nt]
    d = 0.0
    dd = 0.0
    for n in range(nt - 1, -1, -1):
        dd = dd * s + d
        d = d * s + p
        p = p * s + coef[n]
    th = omega * (t0 + s)
    sn = math.sin(th)
    cs = math.cos(th)
    val = p + alpha * sn + beta * cs + const
    d1 = d + omega * (alpha * cs - beta * sn)
    d2 = 2.0 * dd - omega * omega * (alpha * sn + beta * cs)
    return val, d1, d2


@njit(cache=True, inline="always")
def _bracket_root(coef, nt, alpha, beta, omega, t0, const, order, a, b, a_negative, x0):
    """Root of the function (order 0) or of its derivative (order 1) in [a, b].

    The sign at ``a`` is ``a_negative``; the opposite sign holds at ``b``.
    Newton from ``x0``, safeguarded by bisection; returns the bracket end on
    ``b``'s side of the root, at most ``ROOT_TOL`` from it.
    """
    x = x0 if a < x0 < b else 0.5 * (a + b)
    for _ in range(200):
        val, d1, d2 = _evaluate(coef, nt, x, alpha, beta, omega, t0, const)
        if order == 0:
            f = val
            df = d1
        else:
            f = d1
            df = d2
        on_a_side = (f < 0.0) == a_negative
        if on_a_side:
            a = x
        else:
            b = x
        if b - a <= ROOT_TOL:
            break
        if df != 0.0:
            xn = x - f / df
        else:
            xn = 0.5 * (a + b)
        if not (a < xn < b):
            xn = 0.5 * (a + b)
        elif abs(xn - x) < 0.01 * ROOT_TOL:
            # Newton has converged (its error is about its last step, far
            # below the tolerance): the root is at xn, so a point half a
            # tolerance beyond it, towards b, is on b's side.
            return min(b, xn + 0.5 * ROOT_TOL) if on_a_side else xn
        x = xn
    return b


@njit(cache=True, inline="always")
def _hermite_root(g0, gd0, g1, gd1, tau):
    """Root in [0, tau] of the cubic Hermite interpolant of a sign change: a Newton start."""
    u = g0 / (g0 - g1) if g0 != g1 else 0.5
    c1 = tau * gd0
    c2 = 3.0 * (g1 - g0) - tau * (2.0 * gd0 + gd1)
    c3 = 2.0 * (g0 - g1) + tau * (gd0 + gd1)
    for _ in range(4):
        p = g0 + u * (c1 + u * (c2 + u * c3))
        dp = c1 + u * (2.0 * c2 + 3.0 * u * c3)
        if dp == 0.0:
            break
        u = min(1.0, max(0.0, u - p / dp))
    return u * tau


@njit(cache=True, inline="always")
def _quintic_extremum(p0, v0, a0, p1, v1, a1, tau):
    """|q| at the velocity zero of the quintic Hermite interpolant on [0, tau]."""
    c0 = p0
    c1 = tau * v0
    c2 = 0.5 * tau * tau * a0
    r0 = p1 - (c0 + c1 + c2)
    r1 = tau * v1 - (c1 + 2.0 * c2)
    r2 = tau * tau * a1 - 2.0 * c2
    c3 = 10.0 * r0 - 4.0 * r1 + 0.5 * r2
    c4 = -15.0 * r0 + 7.0 * r1 - r2
    c5 = 6.0 * r0 - 3.0 * r1 + 0.5 * r2
    u = v0 / (v0 - v1)
    for _ in range(8):
        d = c1 + u * (2.0 * c2 + u * (3.0 * c3 + u * (4.0 * c4 + 5.0 * c5 * u)))
        dd = 2.0 * c2 + u * (6.0 * c3 + u * (12.0 * c4 + 20.0 * c5 * u))
        if dd == 0.0:
            break
        du = d / dd
        u = min(1.0, max(0.0, u - du))
        if abs(du) < 1e-13:
            break
    return abs(c0 + u * (c1 + u * (c2 + u * (c3 + u * (c4 + u * c5)))))


@njit(cache=True, inline="always")
def _may_switch(airborne, g1, gd0, gd1, tol):
    """Cheap test on the step ends: 1 if the gap crossed zero, 2 if it turned back, else 0.

    In contact the gap is negative: it crossed if it ends above ``tol``, and
    it may have crossed and come back if it rose then fell.  In the air,
    mirrored.  ``tol`` (~1e-14 m) is the rounding floor of the gap: without
    it a switch landing on a stop could flip back and forth on rounding
    noise (seen: 10^6 zero-length events at p = 0.33, omega = 87.3 rad/s).
    """
    if airborne == 0:
        if g1 >= tol:
            return 1
        if gd0 > 0.0 and gd1 < 0.0:
            return 2
    else:
        if g1 < -tol:
            return 1
        if gd0 < 0.0 and gd1 > 0.0:
            return 2
    return 0


@njit(cache=True, inline="always")
def _locate_switch(wheel, mode, crossed, A, bc, Apow, nt, XR, XI, y0, xT, omega, t0, tau, e0, f0, coef,
                   g0, g1, gd0, gd1, tol):
    """Time after t0 of the first contact switch of ``wheel`` in [0, tau], or -1.

    Called only when :func:`_may_switch` flagged the step; ``g0, g1, gd0, gd1``
    are the gap and its rate at the step ends (for the initial guesses).
    """
    row = 2 + wheel
    airborne = (mode >> wheel) & 1
    alpha = XR[mode, row] - y0[wheel]
    beta = XI[mode, row]
    const = -xT[wheel]
    _flow_rate(A, bc, mode, e0, f0)
    _coefficients(Apow, mode, nt, row, e0, f0, coef)
    # In contact the gap starts negative; in the air it starts non-negative.
    start_negative = airborne == 0
    end = tau
    start = 0.0
    if crossed:
        # Right after a switch the gap sits at zero within rounding, and the
        # polynomial may put s = 0 on the wrong side: the switch just made
        # would be found again.  If the gap is moving away from zero, start
        # the bracket where it is clearly on its own side.
        g_start, gd_start, _ = _evaluate(coef, nt, 0.0, alpha, beta, omega, t0, const)
        clear = g_start < -tol if start_negative else g_start >= tol
        moving_away = gd_start < 0.0 if start_negative else gd_start > 0.0
        if not clear and moving_away:
            d = 4.0 * tol / abs(gd_start)
            if d < tau:
                g_d, _, _ = _evaluate(coef, nt, d, alpha, beta, omega, t0, const)
                if (g_d < -tol) if start_negative else (g_d >= tol):
                    start = d
    if not crossed:
        # The gap turns inside the step: does its extremum cross zero?
        end = _bracket_root(coef, nt, alpha, beta, omega, t0, const, 1,
                            0.0, tau, not start_negative, tau * gd0 / (gd0 - gd1))
        gm, _, _ = _evaluate(coef, nt, end, alpha, beta, omega, t0, const)
        if (gm < tol) if start_negative else (gm >= -tol):
            return -1.0
        guess = 0.5 * end
    else:
        guess = _hermite_root(g0, gd0, g1, gd1, tau)
    return _bracket_root(coef, nt, alpha, beta, omega, t0, const, 0,
                         start, end, start_negative, guess)


@njit(cache=True)
def run(omega, A, bs, bc, E, cE, level, h, nt, Apow, XR, XI, y0, xT, w_init,
        t_end, t_window, stops, record, rec_w, rec_mode, ev_t, ev_wheel, ev_kind, ev_w,
        max_events, peaks, air, info):
    """Simulate one road frequency from ``w_init`` at t = 0 to ``stops[-1]``.

    Parameters
    ----------
    omega : road frequency [rad/s].
    A, bs, bc : (4, 8, 8), (4, 8), (4, 8) mode systems (b_sin includes y0).
    E, cE : (4, L, 8, 8), (4, L, 8) exact propagators of the constant-input flow;
        ``level`` selects the one for step ``h`` [s].
    nt, Apow : Taylor order and ``Apow[m, n] = A_m^n / (n + 1)!``, (4, nt, 8, 8).
    XR, XI : (4, 8) harmonic particular solution of each mode at ``omega``.
    y0, xT : (2,) road amplitudes and static tyre compressions [m].
    w_init : (8,) initial [q, q'], taken to be in mode 0 (both wheels down).
    t_end, t_window : end of the run, start of the statistics window [s].
    stops : increasing times at which the state is recorded; last = t_end.
    record : whether to fill ``rec_w`` (len(stops)+1, 8) and ``rec_mode``.
    ev_t, ev_wheel, ev_kind, ev_w : event log (time, 0/1, +1 lift-off / -1
        touch-down, state [q, q'] at the switch), filled up to its length.
    max_events : event budget; exceeding it stops the run with a status.
    peaks, air : (4,), (2,) outputs: max |q_j| and airborne time in the window.
    info : (3,) int outputs: status, steps taken, events.
    """
    n_stops = stops.shape[0]
    tol_t = 1e-13 * max(1.0, t_end)
    gap_tol = 1e-13 * max(max(xT[0], xT[1]), max(y0[0], y0[1]))
    e = np.empty(8)
    e1 = np.empty(8)
    w0 = np.empty(8)
    w1 = np.empty(8)
    hw = np.empty(8)
    f0 = np.empty(8)
    ybuf = np.empty(8)
    tmp = np.empty(8)
    coef = np.empty(nt + 1)
    best = np.full(4, -1.0)
    cand_e = np.zeros((4, 8))
    cand_t0 = np.zeros(4)
    cand_tau = np.zeros(4)
    cand_mode = np.zeros(4, np.int64)
    for j in range(4):
        peaks[j] = 0.0
    air[0] = 0.0
    air[1] = 0.0

    mode = 0
    t = 0.0
    sn0 = 0.0
    cs0 = 1.0
    for i in range(8):
        w0[i] = w_init[i]
    _harmonic_into(XR, XI, mode, sn0, cs0, hw)
    for i in range(8):
        e[i] = w0[i] - hw[i]
    if record:
        for i in range(8):
            rec_w[0, i] = w0[i]
        rec_mode[0] = mode
    sin_h = math.sin(omega * h)
    cos_h = math.cos(omega * h)
    anchor = 0.0
    k = 0
    istop = 0
    n_steps = 0
    n_events = 0
    status = STATUS_OK
    while istop < n_stops:
        stop = stops[istop]
        t_grid = anchor + (k + 1) * h
        at_stop = t_grid >= stop - tol_t
        target = stop if at_stop else t_grid
        tau = target - t
        full = abs(tau - h) <= tol_t
        if full and k % RESYNC != RESYNC - 1:
            # Advance the forcing phase by the rotation through omega h; an
            # exact sin/cos every RESYNC steps bounds the drift to ~1e-15.
            _step(E, cE, mode, level, e, e1)
            sn1 = sn0 * cos_h + cs0 * sin_h
            cs1 = cs0 * cos_h - sn0 * sin_h
        else:
            if full:
                _step(E, cE, mode, level, e, e1)
            else:
                _taylor_advance(A, bc, mode, nt, e, tau, e1, f0, ybuf, tmp)
            sn1 = math.sin(omega * target)
            cs1 = math.cos(omega * target)
        _harmonic_into(XR, XI, mode, sn1, cs1, hw)
        for i in range(8):
            w1[i] = e1[i] + hw[i]

        s_first = np.inf
        wheel_first = -1
        for wheel in range(2):
            row = 2 + wheel
            g1 = w1[row] - y0[wheel] * sn1 - xT[wheel]
            gd0 = w0[row + 4] - y0[wheel] * omega * cs0
            gd1 = w1[row + 4] - y0[wheel] * omega * cs1
            flag = _may_switch((mode >> wheel) & 1, g1, gd0, gd1, gap_tol)
            if flag == 0 or tau <= 0.0:
                continue
            g0 = w0[row] - y0[wheel] * sn0 - xT[wheel]
            s = _locate_switch(wheel, mode, flag == 1, A, bc, Apow, nt, XR, XI, y0, xT, omega,
                               t, tau, e, f0, coef, g0, g1, gd0, gd1, gap_tol)
            if s >= 0.0 and s < s_first:
                s_first = s
                wheel_first = wheel
        if wheel_first >= 0:
            _taylor_advance(A, bc, mode, nt, e, s_first, e1, f0, ybuf, tmp)
            target = t + s_first
            sn1 = math.sin(omega * target)
            cs1 = math.cos(omega * target)
            _harmonic_into(XR, XI, mode, sn1, cs1, hw)
            for i in range(8):
                w1[i] = e1[i] + hw[i]

        if t >= t_window - tol_t:
            dt = target - t
            for wheel in range(2):
                if (mode >> wheel) & 1:
                    air[wheel] += dt
            for j in range(4):
                p = max(abs(w0[j]), abs(w1[j]))
                if p > peaks[j]:
                    peaks[j] = p
                v0 = w0[4 + j]
                v1 = w1[4 + j]
                if v0 * v1 < 0.0:
                    a0 = _acceleration(A, bs, bc, mode, w0, sn0, 4 + j)
                    a1 = _acceleration(A, bs, bc, mode, w1, sn1, 4 + j)
                    est = _quintic_extremum(w0[j], v0, a0, w1[j], v1, a1, dt)
                    if est > best[j]:
                        best[j] = est
                        for i in range(8):
                            cand_e[j, i] = e[i]
                        cand_t0[j] = t
                        cand_tau[j] = dt
                        cand_mode[j] = mode
        n_steps += 1

        if wheel_first >= 0:
            kind = 1 if ((mode >> wheel_first) & 1) == 0 else -1
            if n_events < ev_t.shape[0]:
                ev_t[n_events] = target
                ev_wheel[n_events] = wheel_first
                ev_kind[n_events] = kind
                for i in range(8):
                    ev_w[n_events, i] = w1[i]
            n_events += 1
            if n_events > max_events:
                status = STATUS_EVENT_BUDGET
                break
            mode ^= 1 << wheel_first
            _harmonic_into(XR, XI, mode, sn1, cs1, hw)
            for i in range(8):
                e[i] = w1[i] - hw[i]
            anchor = target
            k = 0
        else:
            for i in range(8):
                e[i] = e1[i]
            if full and not at_stop:
                k += 1
            else:
                anchor = target
                k = 0
        t = target
        sn0 = sn1
        cs0 = cs1
        for i in range(8):
            w0[i] = w1[i]
        if wheel_first < 0 and at_stop:
            istop += 1
            if record:
                for i in range(8):
                    rec_w[istop, i] = w1[i]
                rec_mode[istop] = mode

    # Exact extremum of each coordinate in its best segment.
    for j in range(4):
        if best[j] < 0.0:
            continue
        m = cand_mode[j]
        for i in range(8):
            e1[i] = cand_e[j, i]
        t0 = cand_t0[j]
        _flow_rate(A, bc, m, e1, f0)
        _coefficients(Apow, m, nt, 4 + j, e1, f0, coef)
        v_start, _, _ = _evaluate(coef, nt, 0.0, XR[m, 4 + j], XI[m, 4 + j], omega, t0, 0.0)
        s_star = _bracket_root(coef, nt, XR[m, 4 + j], XI[m, 4 + j], omega, t0, 0.0, 0,
                               0.0, cand_tau[j], v_start < 0.0, 0.5 * cand_tau[j])
        _coefficients(Apow, m, nt, j, e1, f0, coef)
        q_star, _, _ = _evaluate(coef, nt, s_star, XR[m, j], XI[m, j], omega, t0, 0.0)
        if abs(q_star) > peaks[j]:
            peaks[j] = abs(q_star)

    info[0] = status
    info[1] = n_steps
    info[2] = n_events


@njit(cache=True)
def _sweep_one(i, omegas, A, bs, bc, E, cE, levels, hs, nt, Apow, XR, XI, y0, xT,
               w_init, t_ends, max_events, peaks, air, info):
    stops = np.empty(2)
    stops[0] = 0.5 * t_ends[i]
    stops[1] = t_ends[i]
    rec_w = np.empty((0, 8))
    rec_mode = np.empty(0, np.int64)
    ev_t = np.empty(0)
    ev_wheel = np.empty(0, np.int64)
    ev_kind = np.empty(0, np.int64)
    ev_w = np.empty((0, 8))
    run(omegas[i], A, bs, bc, E, cE, levels[i], hs[i], nt, Apow, XR[i], XI[i], y0, xT,
        w_init[i], t_ends[i], stops[0], stops, False, rec_w, rec_mode,
        ev_t, ev_wheel, ev_kind, ev_w, max_events, peaks[i], air[i], info[i])


@njit(cache=True, parallel=True)
def sweep(omegas, order, A, bs, bc, E, cE, levels, hs, nt, Apow, XR, XI, y0, xT,
          w_init, t_ends, max_events, peaks, air, info):
    """Run :func:`run` for every frequency in parallel; statistics over [t_end/2, t_end].

    ``order`` permutes the frequencies so that the threads share long and
    short runs evenly.  Outputs are written at each frequency's own index.
    """
    for idx in prange(omegas.shape[0]):
        _sweep_one(order[idx], omegas, A, bs, bc, E, cE, levels, hs, nt, Apow, XR, XI, y0, xT,
                   w_init, t_ends, max_events, peaks, air, info)


@njit(cache=True)
def sweep_serial(omegas, order, A, bs, bc, E, cE, levels, hs, nt, Apow, XR, XI, y0, xT,
                 w_init, t_ends, max_events, peaks, air, info):
    """:func:`sweep` on one thread, for processes forked after the parallel pool started.

    The OpenMP runtime that numba's parallel layer uses is not fork-safe: a
    forked child that enters it is terminated.  Dash's background jobs and
    Celery's prefork pool fork such children.
    """
    for idx in range(omegas.shape[0]):
        _sweep_one(order[idx], omegas, A, bs, bc, E, cE, levels, hs, nt, Apow, XR, XI, y0, xT,
                   w_init, t_ends, max_events, peaks, air, info)
