"""The exact flow inside one contact mode: steps, Taylor series, polynomials (numba).

The road enters through an input state ``u`` with linear dynamics
``u' = W u``; the road under wheel i is ``C[i] . u``:

* harmonic road (``KIND_HARMONIC``): ``u = [sin wt, cos wt]``, ``W = [[0, w], [-w, 0]]``;
* piecewise-linear road (``KIND_RAMP``, first-order hold between samples):
  ``u = [r1, r2, r1', r2']``, ``W`` nilpotent (``r' = r'``, ``r'' = 0``),
  reset to the next sample's values at every segment boundary.

With ``w' = A w + B u + b_const`` the augmented ``[w, u]`` is autonomous and
affine, so a step is exact: ``w(t + h) = E(h) w + G(h) u + cE(h)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Absolute tolerance on located event and extremum times [s].
ROOT_TOL = 1e-12

KIND_HARMONIC = 0
KIND_RAMP = 1


@njit(cache=True)
def input_matrix(kind, omega, p):
    """``W`` of the input model: the rotation generator, or the ramp's shift (p = 4)."""
    W = np.zeros((p, p))
    if kind == KIND_HARMONIC:
        W[0, 1] = omega
        W[1, 0] = -omega
    else:
        W[0, 2] = 1.0
        W[1, 3] = 1.0
    return W


@njit(cache=True)
def forcing_series(A, B, W, nt, h, R, G):
    """Taylor data of the forcing block.

    ``R[m, k] = T_k / (k + 1)!`` for ``k < nt`` (``T_0 = 0``): the weights of
    ``u' = W u`` in the Taylor coefficients of ``w``; ``G[m] = G(h)``, the
    forcing block of the exact step ``h``.  ``T_1 = B``,
    ``T_k = A T_(k-1) + B W^(k-1)``.  Shapes (4, nt, 8, p) and (4, 8, p).
    """
    p = W.shape[0]
    T = np.empty((8, p))
    S = np.empty((8, p))
    Tn = np.empty((8, p))
    Sn = np.empty((8, p))
    for m in range(4):
        for i in range(8):
            for c in range(p):
                S[i, c] = B[m, i, c]
                T[i, c] = 0.0
                R[m, 0, i, c] = 0.0
                G[m, i, c] = 0.0
        hk = 1.0
        # R_k = (A R_(k-1) + S_(k-1)) / (k + 1),  S_k = S_(k-1) W / (k + 1),  S_0 = B
        for k in range(1, nt + 1):
            hk *= h
            for i in range(8):
                for c in range(p):
                    a = S[i, c]
                    for j in range(8):
                        a += A[m, i, j] * T[j, c]
                    Tn[i, c] = a / (k + 1)
            for i in range(8):
                for c in range(p):
                    T[i, c] = Tn[i, c]
                    G[m, i, c] += (k + 1) * hk * T[i, c]
                    if k < nt:
                        R[m, k, i, c] = T[i, c]
                    a = 0.0
                    for d in range(p):
                        a += S[i, d] * W[d, c]
                    Sn[i, c] = a / (k + 1)
            for i in range(8):
                for c in range(p):
                    S[i, c] = Sn[i, c]


@njit(cache=True, inline="always")
def input_at(kind, omega, breaks, ub, seg, t, u):
    """The exact input state at time ``t`` (segment ``seg`` of a ramp road)."""
    if kind == KIND_HARMONIC:
        u[0] = math.sin(omega * t)
        u[1] = math.cos(omega * t)
    else:
        tau = t - breaks[seg]
        u[0] = ub[seg, 0] + tau * ub[seg, 2]
        u[1] = ub[seg, 1] + tau * ub[seg, 3]
        u[2] = ub[seg, 2]
        u[3] = ub[seg, 3]


@njit(cache=True, inline="always")
def road_state(kind, omega, C, u, road, road_rate):
    """The road under each wheel, ``C u``, and its rate, ``C W u`` (closed forms per input model)."""
    if kind == KIND_HARMONIC:
        for wheel in range(2):
            s = C[wheel, 0]
            c = C[wheel, 1]
            road[wheel] = s * u[0] + c * u[1]
            road_rate[wheel] = omega * (s * u[1] - c * u[0])
    else:
        for wheel in range(2):
            road[wheel] = u[wheel]
            road_rate[wheel] = u[2 + wheel]


@njit(cache=True, inline="always")
def road_acceleration(kind, omega, C, wheel, u):
    """The road's acceleration under ``wheel``, ``C W^2 u``: ``-omega^2 road`` or 0 on a ramp."""
    if kind == KIND_HARMONIC:
        return -omega * omega * (C[wheel, 0] * u[0] + C[wheel, 1] * u[1])
    return 0.0


@njit(cache=True, inline="always")
def load_step(E, cE, G, mode, level, S):
    """S = [E | G | cE] of the mode in force, (8, 8 + p + 1): one small contiguous matrix per step.

    Copied when the mode changes, so the hot loop reads contiguous numbers
    instead of indexing the stacked arrays (a view, ``E[mode]``, would cost an
    atomic reference count, which threads contend for).
    """
    p = G.shape[2]
    for i in range(8):
        for j in range(8):
            S[i, j] = E[mode, level, i, j]
        for c in range(p):
            S[i, 8 + c] = G[mode, i, c]
        S[i, 8 + p] = cE[mode, level, i]


@njit(cache=True, inline="always")
def step(S, w, u, out):
    """out = E w + G u + cE for the full step (S from :func:`load_step`)."""
    p = u.shape[0]
    for i in range(8):
        s = S[i, 8 + p]
        for c in range(p):
            s += S[i, 8 + c] * u[c]
        for j in range(8):
            s += S[i, j] * w[j]
        out[i] = s


@njit(cache=True, inline="always")
def matrix_step(S, M, tmp):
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
def vector_step(S, tan, tmp):
    """Column 0 of ``tan`` <- E times it (a tangent vector over a full step)."""
    for i in range(8):
        s = 0.0
        for j in range(8):
            s += S[i, j] * tan[j, 0]
        tmp[i] = s
    for i in range(8):
        tan[i, 0] = tmp[i]


@njit(cache=True, inline="always")
def rate(A, B, bc, mode, w, u, fw):
    """fw = A w + B u + b_const: the rate of the state."""
    p = u.shape[0]
    for i in range(8):
        s = bc[mode, i]
        for c in range(p):
            s += B[mode, i, c] * u[c]
        for j in range(8):
            s += A[mode, i, j] * w[j]
        fw[i] = s


@njit(cache=True, inline="always")
def rate_row(A, B, bc, mode, row, w, u):
    """Row ``row`` of the state rate A w + B u + b_const."""
    s = bc[mode, row]
    for c in range(u.shape[0]):
        s += B[mode, row, c] * u[c]
    for j in range(8):
        s += A[mode, row, j] * w[j]
    return s


@njit(cache=True, inline="always")
def taylor_advance(A, B, bc, W, mode, nt, w0, u0, tau, out, fw, y, tmp):
    """out = w(tau) from (w0, u0) on the exact flow, by its Taylor series summed forwards.

    Terms ``tau^k Z^(k-1) f / k!`` of the augmented system ``Z`` (state and
    input, 8 + p numbers in ``y`` and ``tmp``) are added until two in a row
    are below 1e-17 of the sum, at most ``nt``: a short partial step (most of
    them, up to a lift-off) needs far fewer than a full one.
    """
    p = u0.shape[0]
    rate(A, B, bc, mode, w0, u0, fw)
    scale = 0.0
    for i in range(8):
        y[i] = tau * fw[i]
        out[i] = w0[i] + y[i]
        scale = max(scale, abs(out[i]))
    for c in range(p):
        a = 0.0
        for d in range(p):
            a += W[c, d] * u0[d]
        y[8 + c] = tau * a
    small = 0
    for k in range(2, nt + 1):
        r = tau / k
        size = 0.0
        for i in range(8):
            t = 0.0
            for c in range(p):
                t += B[mode, i, c] * y[8 + c]
            for j in range(8):
                t += A[mode, i, j] * y[j]
            tmp[i] = r * t
        for c in range(p):
            a = 0.0
            for d in range(p):
                a += W[c, d] * y[8 + d]
            tmp[8 + c] = r * a
        for i in range(8 + p):
            y[i] = tmp[i]
        for i in range(8):
            out[i] += y[i]
            size = max(size, abs(y[i]))
        small = small + 1 if size <= 1e-17 * scale else 0
        if small == 2:
            break


@njit(cache=True)
def taylor_linear(A, mode, nt, v, tau, out, y, tmp):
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
def state_coefficients(Apow, R, mode, nt, row, w0, fw, fu, coef):
    """Taylor coefficients in s of ``w_row(t0 + s)``, given the rates ``fw`` of w and ``fu = W u`` of u."""
    p = fu.shape[0]
    coef[0] = w0[row]
    for n in range(nt):
        s = 0.0
        for c in range(p):
            s += R[mode, n, row, c] * fu[c]
        for j in range(8):
            s += Apow[mode, n, row, j] * fw[j]
        coef[n + 1] = s


@njit(cache=True, inline="always")
def road_coefficients(kind, omega, C, wheel, u0, nt, rc):
    """Taylor coefficients ``rc[n] = C[wheel] . W^n u0 / n!`` of the road under ``wheel``.

    Closed forms: a harmonic road's derivatives cycle through (a, b, -a, -b)
    times omega^n, ``a = C u0`` its value and ``b`` its quadrature; a ramp's
    polynomial is its value and slope.
    """
    if kind == KIND_HARMONIC:
        a = C[wheel, 0] * u0[0] + C[wheel, 1] * u0[1]
        b = C[wheel, 0] * u0[1] - C[wheel, 1] * u0[0]
        f = 1.0
        for n in range(nt + 1):
            r = n % 4
            rc[n] = f * (a if r == 0 else b if r == 1 else -a if r == 2 else -b)
            f *= omega / (n + 1)
    else:
        rc[0] = u0[wheel]
        rc[1] = u0[2 + wheel]
        for n in range(2, nt + 1):
            rc[n] = 0.0


@njit(cache=True, inline="always")
def evaluate(coef, nt, s):
    """Value, first and second derivative of the polynomial ``coef`` at ``s``."""
    p = coef[nt]
    d = 0.0
    dd = 0.0
    for n in range(nt - 1, -1, -1):
        dd = dd * s + d
        d = d * s + p
        p = p * s + coef[n]
    return p, d, 2.0 * dd


@njit(cache=True, inline="always")
def bracket_root(coef, nt, order, a, b, a_negative, x0):
    """Root of the polynomial (order 0) or of its derivative (order 1) in [a, b].

    The sign at ``a`` is ``a_negative``; the opposite sign holds at ``b``.
    Newton from ``x0``, safeguarded by bisection; returns the bracket end on
    ``b``'s side of the root, at most ``ROOT_TOL`` from it.
    """
    x = x0 if a < x0 < b else 0.5 * (a + b)
    for _ in range(200):
        val, d1, d2 = evaluate(coef, nt, x)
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
def hermite_root(g0, gd0, g1, gd1, tau):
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
def quintic_extremum(p0, v0, a0, p1, v1, a1, tau):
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
