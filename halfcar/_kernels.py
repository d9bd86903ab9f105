"""Compiled hot loops of the piecewise-linear solver (numba), and nothing else.

State inside a contact mode.  With ``w = [q, q']``, the forcing phase
``u = [sin wt, cos wt]`` and the mode's system

    w' = A w + B u + b_const,      u' = W u,   W = [[0, w], [-w, 0]],

the augmented state ``z = [w, u]`` obeys an autonomous affine system, so over a
step ``h`` it is propagated *exactly* by its matrix exponential:

    w(t + h) = E(h) w(t) + G(h) u(t) + cE(h).

``E`` and ``cE`` (``[E cE; 0 1] = expm([A b_const; 0 0] h)``) depend on the
mode and the step only and come from scipy.  The forcing block ``G(h)`` (8 x 2)
depends on the frequency; it is summed here from its Taylor series
``G = sum_k T_k h^k / k!``, ``T_1 = B``, ``T_k = A T_(k-1) + B W^(k-1)``,
which converges to machine precision because ``h max(rho, w) <= 2 pi / 6``
(``rho`` the fastest eigenvalue modulus).  Nothing is divided by
``(i w I - A)``: the flow stays exact next to an undamped or lightly damped
resonance, where a harmonic particular solution would lose digits.

Partial steps (up to a lift-off, or up to an output time) use the Taylor
series of the same flow.

Events.  The tyre gap ``g_i = x_i - x_ri(t) - x_Ti`` is a linear functional of
the state, so inside a step it is a polynomial (the Taylor series of ``w``)
minus the road sinusoid, with exact derivatives.  A sign change at the step
ends, or a local extremum of the gap that crosses zero between them (found as
the root of ``g'``), is located by a safeguarded Newton iteration on that
function to ``ROOT_TOL`` seconds, and the state is moved there.

Tangent dynamics.  The tyre force is continuous at a switch (``kt x_Ti = W_i``),
so the variational equation has no jump there (saltation matrix = identity)
and ``d w(t + h) / d w(t) = E(h)`` of the mode in force: the kernel can carry
a tangent matrix (the monodromy of a periodic orbit) or a tangent vector
renormalised at each output time (Benettin's largest Lyapunov exponent).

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

#: Tangent propagation: none, a matrix (monodromy), a renormalised vector (Lyapunov).
TANGENT_NONE = 0
TANGENT_MATRIX = 1
TANGENT_VECTOR = 2


@njit(cache=True)
def forcing_series(A, B, omega, nt, h, R, G):
    """Taylor data of the forcing block for one frequency.

    ``R[m, k] = T_k / (k + 1)!`` for ``k < nt`` (``T_0 = 0``): the weights of
    ``u`` in the Taylor coefficients of ``w``; ``G[m] = G(h)``, the forcing
    block of the exact step ``h``.  Shapes (4, nt, 8, 2) and (4, 8, 2).
    """
    T = np.empty((8, 2))
    S = np.empty((8, 2))
    Tn = np.empty((8, 2))
    for m in range(4):
        for i in range(8):
            S[i, 0] = B[m, i, 0]
            S[i, 1] = B[m, i, 1]
            T[i, 0] = 0.0
            T[i, 1] = 0.0
            R[m, 0, i, 0] = 0.0
            R[m, 0, i, 1] = 0.0
            G[m, i, 0] = 0.0
            G[m, i, 1] = 0.0
        hk = 1.0
        # R_k = (A R_(k-1) + S_(k-1)) / (k + 1),  S_k = S_(k-1) W / (k + 1),  S_0 = B
        for k in range(1, nt + 1):
            hk *= h
            for i in range(8):
                a0 = S[i, 0]
                a1 = S[i, 1]
                for j in range(8):
                    a0 += A[m, i, j] * T[j, 0]
                    a1 += A[m, i, j] * T[j, 1]
                Tn[i, 0] = a0 / (k + 1)
                Tn[i, 1] = a1 / (k + 1)
            for i in range(8):
                T[i, 0] = Tn[i, 0]
                T[i, 1] = Tn[i, 1]
                G[m, i, 0] += (k + 1) * hk * T[i, 0]
                G[m, i, 1] += (k + 1) * hk * T[i, 1]
                if k < nt:
                    R[m, k, i, 0] = T[i, 0]
                    R[m, k, i, 1] = T[i, 1]
                s0 = S[i, 0]
                S[i, 0] = -omega * S[i, 1] / (k + 1)
                S[i, 1] = omega * s0 / (k + 1)


@njit(cache=True, inline="always")
def _load_step(E, cE, G, mode, level, S):
    """S = [E | G | cE] of the mode in force, (8, 11): one small contiguous matrix per full step.

    Copied when the mode changes, so the hot loop reads 88 contiguous numbers
    instead of indexing the stacked arrays (a view, ``E[mode]``, would cost an
    atomic reference count, which threads contend for).
    """
    for i in range(8):
        for j in range(8):
            S[i, j] = E[mode, level, i, j]
        S[i, 8] = G[mode, i, 0]
        S[i, 9] = G[mode, i, 1]
        S[i, 10] = cE[mode, level, i]


@njit(cache=True, inline="always")
def _step(S, w, sn, cs, out):
    """out = E w + G u + cE for the full step (S from :func:`_load_step`)."""
    for i in range(8):
        s = S[i, 10] + S[i, 8] * sn + S[i, 9] * cs
        for j in range(8):
            s += S[i, j] * w[j]
        out[i] = s


@njit(cache=True, inline="always")
def _matrix_step(S, M, tmp):
    """M <- E M (the tangent matrix over a full step; E is S[:, :8])."""
    for i in range(8):
        for c in range(8):
            s = 0.0
            for j in range(8):
                s += S[i, j] * M[j, c]
            tmp[i, c] = s
    for i in range(8):
        for c in range(8):
            M[i, c] = tmp[i, c]


@njit(cache=True, inline="always")
def _vector_step(S, tan, tmp):
    """Column 0 of ``tan`` <- E times it (a tangent vector over a full step)."""
    for i in range(8):
        s = 0.0
        for j in range(8):
            s += S[i, j] * tan[j, 0]
        tmp[i] = s
    for i in range(8):
        tan[i, 0] = tmp[i]


@njit(cache=True, inline="always")
def _rate(A, B, bc, omega, mode, w, sn, cs, fw):
    """fw = A w + B u + b_const: the rate of the state; ``(w cs, -w sn)`` is that of u."""
    for i in range(8):
        s = bc[mode, i] + B[mode, i, 0] * sn + B[mode, i, 1] * cs
        for j in range(8):
            s += A[mode, i, j] * w[j]
        fw[i] = s


@njit(cache=True, inline="always")
def _rate_row(A, B, bc, mode, row, w, sn, cs):
    """Row ``row`` of the state rate A w + B u + b_const."""
    s = bc[mode, row] + B[mode, row, 0] * sn + B[mode, row, 1] * cs
    for j in range(8):
        s += A[mode, row, j] * w[j]
    return s


@njit(cache=True, inline="always")
def _taylor_advance(A, B, bc, omega, mode, nt, w0, sn, cs, tau, out, fw, y, tmp):
    """out = w(tau) from (w0, u0) on the exact flow, by its Taylor series summed forwards.

    Terms ``tau^k Z^(k-1) f / k!`` of the augmented system ``Z`` (state and
    phase, 10 numbers in ``y`` and ``tmp``) are added until two in a row are
    below 1e-17 of the sum, at most ``nt``: a short partial step (most of
    them, up to a lift-off) needs far fewer than a full one.
    """
    _rate(A, B, bc, omega, mode, w0, sn, cs, fw)
    scale = 0.0
    for i in range(8):
        y[i] = tau * fw[i]
        out[i] = w0[i] + y[i]
        scale = max(scale, abs(out[i]))
    y[8] = tau * omega * cs
    y[9] = -tau * omega * sn
    small = 0
    for k in range(2, nt + 1):
        r = tau / k
        size = 0.0
        for i in range(8):
            t = B[mode, i, 0] * y[8] + B[mode, i, 1] * y[9]
            for j in range(8):
                t += A[mode, i, j] * y[j]
            tmp[i] = r * t
        tmp[8] = r * omega * y[9]
        tmp[9] = -r * omega * y[8]
        for i in range(10):
            y[i] = tmp[i]
        for i in range(8):
            out[i] += y[i]
            size = max(size, abs(y[i]))
        small = small + 1 if size <= 1e-17 * scale else 0
        if small == 2:
            break


@njit(cache=True, inline="always")
def _taylor_linear(A, mode, nt, v, tau, out, f, y, tmp):
    """out = expm(A tau) v by the Taylor series summed forwards (tangents over a partial step).

    Stops when two terms in a row are below 1e-17 of the sum, at most ``nt``.
    """
    scale = 0.0
    for i in range(8):
        y[i] = v[i]
        out[i] = v[i]
        scale = max(scale, abs(v[i]))
    small = 0
    for k in range(1, nt + 1):
        r = tau / k
        size = 0.0
        for i in range(8):
            t = 0.0
            for j in range(8):
                t += A[mode, i, j] * y[j]
            tmp[i] = r * t
        for i in range(8):
            y[i] = tmp[i]
            out[i] += y[i]
            size = max(size, abs(y[i]))
        small = small + 1 if size <= 1e-17 * max(scale, 1e-300) else 0
        if small == 2:
            break


@njit(cache=True, inline="always")
def _coefficients(Apow, R, mode, nt, row, w0, fw, sn, cs, omega, coef):
    """Taylor coefficients in s of ``w_row(t0 + s)``, given ``fw`` = the rate at t0."""
    fu0 = omega * cs
    fu1 = -omega * sn
    coef[0] = w0[row]
    for n in range(nt):
        s = R[mode, n, row, 0] * fu0 + R[mode, n, row, 1] * fu1
        for j in range(8):
            s += Apow[mode, n, row, j] * fw[j]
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
    """q at the velocity zero of the quintic Hermite interpolant on [0, tau] (signed)."""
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
    return c0 + u * (c1 + u * (c2 + u * (c3 + u * (c4 + u * c5))))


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
def _locate_switch(wheel, mode, crossed, A, B, bc, Apow, R, nt, road, xT, omega, t0, tau, w0, sn, cs,
                   fw, coef, g0, g1, gd0, gd1, tol):
    """Time after t0 of the first contact switch of ``wheel`` in [0, tau], or -1.

    Called only when :func:`_may_switch` flagged the step; ``g0, g1, gd0, gd1``
    are the gap and its rate at the step ends (for the initial guesses).
    """
    row = 2 + wheel
    airborne = (mode >> wheel) & 1
    alpha = -road[wheel, 0]
    beta = -road[wheel, 1]
    const = -xT[wheel]
    _rate(A, B, bc, omega, mode, w0, sn, cs, fw)
    _coefficients(Apow, R, mode, nt, row, w0, fw, sn, cs, omega, coef)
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


@njit(cache=True, inline="always")
def _advance_tangent(tangent, A, mode, nt, tan, tau, vec, v1, f, y, tmp):
    """Carry the tangent matrix (column by column) or vector over a partial step ``tau``."""
    if tangent == TANGENT_MATRIX:
        for c in range(8):
            for i in range(8):
                vec[i] = tan[i, c]
            _taylor_linear(A, mode, nt, vec, tau, v1, f, y, tmp)
            for i in range(8):
                tan[i, c] = v1[i]
    elif tangent == TANGENT_VECTOR:
        for i in range(8):
            vec[i] = tan[i, 0]
        _taylor_linear(A, mode, nt, vec, tau, v1, f, y, tmp)
        for i in range(8):
            tan[i, 0] = v1[i]


@njit(cache=True, inline="always")
def _close_interval(A, B, bc, Apow, R, nt, omega, road, best, cand_w, cand_t0, cand_tau, cand_mode, ipk,
                    peaks, stop_peaks, istop, wc, fw, coef):
    """Close a stop interval: the exact extremum of each tracked quantity's best segment.

    Quantities 0-3 are ``|q_j|``; 4 and 5 the tyre extensions ``x_i - x_ri``
    (signed: their maximum).  The interval's sampled maximum ``ipk`` is raised
    to the located extremum, written to ``stop_peaks[istop]`` (``|q_j|``
    only) when that log exists, and folded into ``peaks``; the interval's
    records are reset.
    """
    for j in range(6):
        if best[j] > -np.inf:
            m = cand_mode[j]
            for i in range(8):
                wc[i] = cand_w[j, i]
            t0 = cand_t0[j]
            sn = math.sin(omega * t0)
            cs = math.cos(omega * t0)
            _rate(A, B, bc, omega, m, wc, sn, cs, fw)
            if j < 4:
                row, a_val, b_val, a_rate, b_rate = j, 0.0, 0.0, 0.0, 0.0
            else:
                row = j - 2
                ys = road[j - 4, 0]
                yc = road[j - 4, 1]
                a_val, b_val, a_rate, b_rate = -ys, -yc, omega * yc, -omega * ys
            _coefficients(Apow, R, m, nt, row + 4, wc, fw, sn, cs, omega, coef)
            r_start, _, _ = _evaluate(coef, nt, 0.0, a_rate, b_rate, omega, t0, 0.0)
            s_star = _bracket_root(coef, nt, a_rate, b_rate, omega, t0, 0.0, 0,
                                   0.0, cand_tau[j], r_start < 0.0, 0.5 * cand_tau[j])
            _coefficients(Apow, R, m, nt, row, wc, fw, sn, cs, omega, coef)
            q_star, _, _ = _evaluate(coef, nt, s_star, a_val, b_val, omega, t0, 0.0)
            value = abs(q_star) if j < 4 else q_star
            if value > ipk[j]:
                ipk[j] = value
        if ipk[j] > peaks[j]:
            peaks[j] = ipk[j]
        if j < 4 and istop < stop_peaks.shape[0]:
            stop_peaks[istop, j] = ipk[j]
        ipk[j] = 0.0 if j < 4 else -np.inf
        best[j] = -np.inf


@njit(cache=True, nogil=True)
def integrate(omega, A, B, bc, E, cE, level, h, nt, Apow, R, G, road, xT, w_init, mode0,
        t_window, stops, record, rec_w, rec_mode, ev_t, ev_wheel, ev_kind, ev_w,
        max_events, tangent, tan, lyap_from, lyap, peaks, stop_peaks, air, info):
    """Simulate one road frequency from ``w_init`` at t = 0 to ``stops[-1]``.

    Parameters
    ----------
    omega : road frequency [rad/s].
    A, B, bc : (4, 8, 8), (4, 8, 2), (4, 8) mode systems ``w' = A w + B u + bc``,
        ``u = [sin wt, cos wt]``.
    E, cE : (4, L, 8, 8), (4, L, 8) exact propagators of ``w' = A w + bc``;
        ``level`` selects the one for step ``h`` [s].
    nt, Apow : Taylor order and ``Apow[m, n] = A_m^n / (n + 1)!``, (4, nt, 8, 8).
    road : (2, 2) road under wheel i: ``road[i, 0] sin wt + road[i, 1] cos wt`` [m].
    xT : (2,) static tyre compressions [m].
    w_init, mode0 : (8,) initial [q, q'] and the contact mode it is in.
    t_window : start of the statistics window [s].
    stops : increasing times at which the state is recorded; last = end of the run.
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
    n_stops = stops.shape[0]
    t_end = stops[n_stops - 1]
    tol_t = 1e-13 * max(1.0, t_end)
    scale = max(max(xT[0], xT[1]), max(abs(road[0, 0]) + abs(road[0, 1]), abs(road[1, 0]) + abs(road[1, 1])))
    gap_tol = 1e-13 * scale
    w0 = np.empty(8)
    w1 = np.empty(8)
    fw = np.empty(8)
    ybuf = np.empty(10)
    tmp = np.empty(10)
    coef = np.empty(nt + 1)
    vec = np.empty(8)
    v1 = np.empty(8)
    tmat = np.empty((8, 8))
    S = np.empty((8, 11))
    best = np.full(6, -np.inf)
    ipk = np.zeros(6)
    ipk[4] = -np.inf
    ipk[5] = -np.inf
    cand_w = np.zeros((6, 8))
    cand_t0 = np.zeros(6)
    cand_tau = np.zeros(6)
    cand_mode = np.zeros(6, np.int64)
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
    _load_step(E, cE, G, mode, level, S)
    t = 0.0
    sn0 = 0.0
    cs0 = 1.0
    for i in range(8):
        w0[i] = w_init[i]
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
            _step(S, w0, sn0, cs0, w1)
            sn1 = sn0 * cos_h + cs0 * sin_h
            cs1 = cs0 * cos_h - sn0 * sin_h
        else:
            if full:
                _step(S, w0, sn0, cs0, w1)
            else:
                _taylor_advance(A, B, bc, omega, mode, nt, w0, sn0, cs0, tau, w1, fw, ybuf, tmp)
            sn1 = math.sin(omega * target)
            cs1 = math.cos(omega * target)

        s_first = np.inf
        wheel_first = -1
        for wheel in range(2):
            row = 2 + wheel
            ys = road[wheel, 0]
            yc = road[wheel, 1]
            g1 = w1[row] - ys * sn1 - yc * cs1 - xT[wheel]
            gd0 = w0[row + 4] - omega * (ys * cs0 - yc * sn0)
            gd1 = w1[row + 4] - omega * (ys * cs1 - yc * sn1)
            flag = _may_switch((mode >> wheel) & 1, g1, gd0, gd1, gap_tol)
            if flag == 0 or tau <= 0.0:
                continue
            g0 = w0[row] - ys * sn0 - yc * cs0 - xT[wheel]
            s = _locate_switch(wheel, mode, flag == 1, A, B, bc, Apow, R, nt, road, xT, omega,
                               t, tau, w0, sn0, cs0, fw, coef, g0, g1, gd0, gd1, gap_tol)
            if s >= 0.0 and s < s_first:
                s_first = s
                wheel_first = wheel
        if wheel_first >= 0:
            _taylor_advance(A, B, bc, omega, mode, nt, w0, sn0, cs0, s_first, w1, fw, ybuf, tmp)
            target = t + s_first
            sn1 = math.sin(omega * target)
            cs1 = math.cos(omega * target)
        dt = target - t
        if tangent != TANGENT_NONE:
            if wheel_first < 0 and full:
                if tangent == TANGENT_MATRIX:
                    _matrix_step(S, tan, tmat)
                else:
                    _vector_step(S, tan, v1)
            else:
                _advance_tangent(tangent, A, mode, nt, tan, dt, vec, v1, fw, ybuf, tmp)

        if t >= t_window - tol_t:
            for wheel in range(2):
                if (mode >> wheel) & 1:
                    air[wheel] += dt
            for j in range(4):
                p = max(abs(w0[j]), abs(w1[j]))
                if p > ipk[j]:
                    ipk[j] = p
                va = w0[4 + j]
                vb = w1[4 + j]
                if va * vb < 0.0:
                    a0 = _rate_row(A, B, bc, mode, 4 + j, w0, sn0, cs0)
                    a1 = _rate_row(A, B, bc, mode, 4 + j, w1, sn1, cs1)
                    est = abs(_quintic_extremum(w0[j], va, a0, w1[j], vb, a1, dt))
                    if est > best[j]:
                        best[j] = est
                        for i in range(8):
                            cand_w[j, i] = w0[i]
                        cand_t0[j] = t
                        cand_tau[j] = dt
                        cand_mode[j] = mode
            for wheel in range(2):
                j = 4 + wheel
                ys = road[wheel, 0]
                yc = road[wheel, 1]
                e0 = w0[2 + wheel] - ys * sn0 - yc * cs0
                e1 = w1[2 + wheel] - ys * sn1 - yc * cs1
                p = max(e0, e1)
                if p > ipk[j]:
                    ipk[j] = p
                r0 = w0[6 + wheel] - omega * (ys * cs0 - yc * sn0)
                r1 = w1[6 + wheel] - omega * (ys * cs1 - yc * sn1)
                if r0 > 0.0 and r1 < 0.0:
                    a0 = _rate_row(A, B, bc, mode, 6 + wheel, w0, sn0, cs0) + omega * omega * (ys * sn0 + yc * cs0)
                    a1 = _rate_row(A, B, bc, mode, 6 + wheel, w1, sn1, cs1) + omega * omega * (ys * sn1 + yc * cs1)
                    est = _quintic_extremum(e0, r0, a0, e1, r1, a1, dt)
                    if est > best[j]:
                        best[j] = est
                        for i in range(8):
                            cand_w[j, i] = w0[i]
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
            _load_step(E, cE, G, mode, level, S)
            anchor = target
            k = 0
        elif full and not at_stop:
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
            _close_interval(A, B, bc, Apow, R, nt, omega, road, best, cand_w, cand_t0, cand_tau, cand_mode, ipk,
                            peaks, stop_peaks, istop, vec, fw, coef)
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
def run(omega, A, B, bc, E, cE, level, h, nt, Apow, road, xT, w_init, mode0,
        t_window, stops, record, rec_w, rec_mode, ev_t, ev_wheel, ev_kind, ev_w,
        max_events, tangent, tan, lyap_from, lyap, peaks, stop_peaks, air, info):
    """:func:`integrate`, with the frequency's forcing data computed first (one call per run)."""
    R = np.empty((4, nt, 8, 2))
    G = np.empty((4, 8, 2))
    forcing_series(A, B, omega, nt, h, R, G)
    integrate(omega, A, B, bc, E, cE, level, h, nt, Apow, R, G, road, xT, w_init, mode0,
              t_window, stops, record, rec_w, rec_mode, ev_t, ev_wheel, ev_kind, ev_w,
              max_events, tangent, tan, lyap_from, lyap, peaks, stop_peaks, air, info)


@njit(cache=True, inline="always")
def _contact_mode(w, road, xT, omega):
    """The contact mode of state ``w`` at t = 0 from its tyre gaps (see ``flow.contact_mode``)."""
    mode = 0
    for wheel in range(2):
        gap = w[2 + wheel] - road[wheel, 1] - xT[wheel]
        rate = w[6 + wheel] - omega * road[wheel, 0]
        tol = 1e-13 * max(xT[wheel], abs(road[wheel, 0]) + abs(road[wheel, 1]))
        if gap > tol or (abs(gap) <= tol and rate > 0.0):
            mode |= 1 << wheel
    return mode


@njit(cache=True, nogil=True)
def shoot(omega, A, B, bc, E, cE, level, h, nt, Apow, road, xT, z0, n_periods, period, tol, max_iter,
          max_events, J_guess, use_guess, z, rec_w, rec_mode, tan, peaks, stop_peaks, air, out):
    """Newton on ``P^n(z) - z = 0`` with the exact monodromy, damped by halving: all in one call.

    With ``use_guess``, chord steps with the monodromy ``J_guess`` (e.g. the
    orbit's at the previous frequency of a continuation) come first, on runs
    that carry no tangent (three times cheaper); as soon as one does not
    shrink the residual fourfold, or once converged, the exact monodromy is
    computed and Newton finishes.  ``z`` (8,) returns the last iterate; ``rec_w``, ``rec_mode``, ``tan``,
    ``peaks``, ``stop_peaks`` (n, 4), ``air`` hold the run of ``n_periods``
    road periods from it (states at every period, monodromy, peaks).
    ``out`` (6,): status (0 converged, 1 event budget, 2 singular Jacobian,
    3 stalled, 4 no convergence), iterations, residual, events, steps of the
    last run, total steps.
    """
    R = np.empty((4, nt, 8, 2))
    G = np.empty((4, 8, 2))
    forcing_series(A, B, omega, nt, h, R, G)
    stops = period * np.arange(1, n_periods + 1).astype(np.float64)
    ev_t = np.empty(0)
    ev_wheel = np.empty(0, np.int64)
    ev_kind = np.empty(0, np.int64)
    ev_w = np.empty((0, 8))
    lyap = np.empty(2)
    info = np.zeros(3, np.int64)
    t_rec = np.empty_like(rec_w)
    t_mode = np.empty_like(rec_mode)
    t_tan = np.empty((8, 8))
    t_peaks = np.empty(6)
    t_sp = np.empty_like(stop_peaks)
    t_air = np.empty(2)
    trial = np.empty(8)
    F = np.empty(8)
    total = 0
    for i in range(8):
        z[i] = z0[i]

    def one(zz, rw, rm, tn, pk, sp, ar, tangent):
        for r in range(8):
            for c in range(8):
                tn[r, c] = 1.0 if r == c else 0.0
        integrate(omega, A, B, bc, E, cE, level, h, nt, Apow, R, G, road, xT, zz,
                  _contact_mode(zz, road, xT, omega), 0.0, stops, True, rw, rm, ev_t, ev_wheel, ev_kind,
                  ev_w, max_events, tangent, tn, 0, lyap, pk, sp, ar, info)
        return info[0], info[1], info[2]

    it = 0
    if use_guess:
        Jc = J_guess - np.eye(8)
        status, steps, events = one(z, rec_w, rec_mode, tan, peaks, stop_peaks, air, TANGENT_NONE)
        total += steps
        res = 0.0
        for i in range(8):
            F[i] = rec_w[n_periods, i] - z[i]
            res = max(res, abs(F[i]))
        while status == STATUS_OK and res > tol and it < max_iter and math.isfinite(res):
            try:
                step = np.linalg.solve(Jc, -F)
            except Exception:
                break
            for i in range(8):
                trial[i] = z[i] + step[i]
            status_t, steps_t, events_t = one(trial, t_rec, t_mode, t_tan, t_peaks, t_sp, t_air, TANGENT_NONE)
            total += steps_t
            res_t = 0.0
            for i in range(8):
                res_t = max(res_t, abs(t_rec[n_periods, i] - trial[i]))
            if status_t != STATUS_OK or not res_t < 0.25 * res:
                break
            it += 1
            res = res_t
            for i in range(8):
                z[i] = trial[i]
                F[i] = t_rec[n_periods, i] - trial[i]
    status, steps, events = one(z, rec_w, rec_mode, tan, peaks, stop_peaks, air, TANGENT_MATRIX)
    total += steps
    res = 0.0
    for i in range(8):
        F[i] = rec_w[n_periods, i] - z[i]
        res = max(res, abs(F[i]))
    code = 4
    while True:
        if status != STATUS_OK:
            code = 1
            break
        if res <= tol:
            code = 0
            break
        if it == max_iter or not math.isfinite(res):
            code = 4
            break
        J = tan - np.eye(8)
        try:
            step = np.linalg.solve(J, -F)
        except Exception:
            code = 2
            break
        lam = 1.0
        accepted = False
        while lam >= 1.0 / 64:
            ok = True
            for i in range(8):
                trial[i] = z[i] + lam * step[i]
                if not (abs(trial[i]) < 1e3):
                    ok = False
            if ok:
                status_t, steps_t, events_t = one(trial, t_rec, t_mode, t_tan, t_peaks, t_sp, t_air,
                                                  TANGENT_MATRIX)
                total += steps_t
                res_t = 0.0
                for i in range(8):
                    res_t = max(res_t, abs(t_rec[n_periods, i] - trial[i]))
                if status_t != STATUS_OK:
                    status = status_t
                    accepted = True
                    break
                if res_t < res or lam < 1.0 / 32:
                    accepted = True
                    break
            lam *= 0.5
        if not accepted:
            code = 3
            break
        it += 1
        for i in range(8):
            z[i] = trial[i]
            F[i] = t_rec[n_periods, i] - trial[i]
        rec_w[:] = t_rec
        rec_mode[:] = t_mode
        tan[:] = t_tan
        peaks[:] = t_peaks
        stop_peaks[:] = t_sp
        air[:] = t_air
        res = res_t
        steps = steps_t
        events = events_t
    out[0] = code
    out[1] = it
    out[2] = res
    out[3] = events
    out[4] = steps
    out[5] = total


@njit(cache=True)
def _sweep_one(i, omegas, A, B, bc, E, cE, levels, hs, nt, Apow, road, xT,
               w_init, modes, t_ends, t_windows, max_events, peaks, air, info):
    stops = np.empty(2)
    stops[0] = 0.5 * t_ends[i]
    stops[1] = t_ends[i]
    rec_w = np.empty((0, 8))
    rec_mode = np.empty(0, np.int64)
    ev_t = np.empty(0)
    ev_wheel = np.empty(0, np.int64)
    ev_kind = np.empty(0, np.int64)
    ev_w = np.empty((0, 8))
    tan = np.empty((8, 8))
    lyap = np.empty(2)
    stop_peaks = np.empty((0, 4))
    run(omegas[i], A, B, bc, E, cE, levels[i], hs[i], nt, Apow, road, xT,
        w_init[i], modes[i], t_windows[i], stops, False, rec_w, rec_mode,
        ev_t, ev_wheel, ev_kind, ev_w, max_events, TANGENT_NONE, tan, 0, lyap, peaks[i], stop_peaks,
        air[i], info[i])


@njit(cache=True, parallel=True)
def sweep(omegas, order, A, B, bc, E, cE, levels, hs, nt, Apow, road, xT,
          w_init, modes, t_ends, t_windows, max_events, peaks, air, info):
    """Run :func:`run` for every frequency in parallel; statistics over [t_window, t_end].

    ``w_init`` and ``modes`` (the initial state and its contact mode) are per
    frequency (leading axis).
    ``order`` permutes the frequencies so that the threads share long and
    short runs evenly.  Outputs are written at each frequency's own index.
    """
    for idx in prange(omegas.shape[0]):
        _sweep_one(order[idx], omegas, A, B, bc, E, cE, levels, hs, nt, Apow, road, xT,
                   w_init, modes, t_ends, t_windows, max_events, peaks, air, info)


@njit(cache=True)
def sweep_serial(omegas, order, A, B, bc, E, cE, levels, hs, nt, Apow, road, xT,
                 w_init, modes, t_ends, t_windows, max_events, peaks, air, info):
    """:func:`sweep` on one thread, for processes forked after the parallel pool started.

    The OpenMP runtime that numba's parallel layer uses is not fork-safe: a
    forked child that enters it is terminated.  Dash's background jobs and
    Celery's prefork pool fork such children.
    """
    for idx in range(omegas.shape[0]):
        _sweep_one(order[idx], omegas, A, B, bc, E, cE, levels, hs, nt, Apow, road, xT,
                   w_init, modes, t_ends, t_windows, max_events, peaks, air, info)
