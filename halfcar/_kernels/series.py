"""The exact flow inside one contact mode: run data, steps, Taylor series, polynomials (numba).

The road enters through an input state ``u`` with linear dynamics
``u' = W u``; the road under wheel i is ``C[i] . u``:

* harmonic road (``KIND_HARMONIC``): ``u = [sin wt, cos wt]``, ``W = [[0, w], [-w, 0]]``;
* piecewise-linear road (``KIND_RAMP``, first-order hold between samples):
  ``u = [r1, r2, r1', r2']``, ``W`` nilpotent (``r' = r'``, ``r'' = 0``),
  reset to the next sample's values at every segment boundary.

With ``w' = A w + B u + b_const`` the augmented ``[w, u]`` is autonomous and
affine, so a step is exact: ``w(t + h) = E(h) w + G(h) u + cE(h)``.

Layout.  What the loop reads at every step is stored *by column*, one
8-vector per column, flattened per mode into arrays indexed
``[mode, 8 column + row]`` (:func:`prepare` builds them once per run):

* ``SF[m]``: the exact step ``[E | G | cE]`` (8 + p + 1 columns);
* ``RF[m]``: the rate ``[b_const | B | A]`` (1 + p + 8 columns).

A matrix-vector product is then eight accumulators, one per row, updated
column by column: it vectorises, stays in registers, needs no copy when the
mode changes, and adds every row's terms in the order of a row-by-row loop.
The Taylor tables of the coefficient polynomials, ``AT[m, row, j, n] =
(A_m^n / (n + 1)!)[row, j]`` (from the flow) and ``RT[m, row, c, n] =
T_n[row, c] / (n + 1)!`` (per run, :func:`forcing_series`), are contiguous in
the order ``n``, so one row's coefficients are a handful of vector products.

Arithmetic.  Every rounded operation is the one the row-by-row code did, in
its order, with no fused multiply-add: results are bit for bit those of the
straightforward loops.  One structural fact is used: the position rows of
every mode's system are ``q' = q'`` exactly (``A = [0 I]``, no forcing; see
``halfcar.flow.check_kinematic``), so a sum over such a row is its one
non-zero term, which is what the full sum rounds to anyway; it is not
multiplied out.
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
def forcing_series(A, B, W, nt, h, RT, G):
    """Taylor data of the forcing block.

    ``RT[m, i, c, k] = T_k[i, c] / (k + 1)!`` for ``k < nt`` (``T_0 = 0``):
    the weights of ``u' = W u`` in the Taylor coefficients of ``w``;
    ``G[m] = G(h)``, the forcing block of the exact step ``h``.  ``T_1 = B``,
    ``T_k = A T_(k-1) + B W^(k-1)``.  Shapes (4, 8, p, nt) and (4, 8, p).
    The position rows of ``A`` are ``[0 I]`` and those of ``B`` zero, so
    their sums reduce to the one term; the rate rows are summed in full.
    """
    p = W.shape[0]
    T = np.empty((8, p))
    S = np.empty((4, p))
    Tn = np.empty((4, p))
    Sn = np.empty((4, p))
    for m in range(4):
        for i in range(8):
            for c in range(p):
                T[i, c] = 0.0
                RT[m, i, c, 0] = 0.0
                G[m, i, c] = 0.0
        for r in range(4):
            for c in range(p):
                S[r, c] = B[m, 4 + r, c]
        hk = 1.0
        # R_k = (A R_(k-1) + S_(k-1)) / (k + 1),  S_k = S_(k-1) W / (k + 1),  S_0 = B
        for k in range(1, nt + 1):
            hk *= h
            for r in range(4):
                for c in range(p):
                    a = S[r, c]
                    for j in range(8):
                        a += A[m, 4 + r, j] * T[j, c]
                    Tn[r, c] = a / (k + 1)
            for r in range(4):
                for c in range(p):
                    T[r, c] = T[4 + r, c] / (k + 1)
                    T[4 + r, c] = Tn[r, c]
            for i in range(8):
                for c in range(p):
                    G[m, i, c] += (k + 1) * hk * T[i, c]
                    if k < nt:
                        RT[m, i, c, k] = T[i, c]
            for r in range(4):
                for c in range(p):
                    a = 0.0
                    for d in range(p):
                        a += S[r, d] * W[d, c]
                    Sn[r, c] = a / (k + 1)
            for r in range(4):
                for c in range(p):
                    S[r, c] = Sn[r, c]


@njit(cache=True)
def prepare(kind, omega, A, B, bc, E, cE, level, h, nt):
    """The per-run data of one road: ``SF``, ``RF``, ``RT`` (see the module notes), ``W``, ``fac``.

    ``fac[n] = omega^n / n!`` (accumulated as ``fac[n] = fac[n - 1] * (omega / n)``),
    the factors of a harmonic road's Taylor coefficients.
    """
    p = B.shape[2]
    W = input_matrix(kind, omega, p)
    RT = np.empty((4, 8, p, nt))
    G = np.empty((4, 8, p))
    forcing_series(A, B, W, nt, h, RT, G)
    SF = np.empty((4, 8 * (9 + p)))
    RF = np.empty((4, 8 * (9 + p)))
    for m in range(4):
        for i in range(8):
            for j in range(8):
                SF[m, 8 * j + i] = E[m, level, i, j]
                RF[m, 8 * (1 + p + j) + i] = A[m, i, j]
            for c in range(p):
                SF[m, 8 * (8 + c) + i] = G[m, i, c]
                RF[m, 8 * (1 + c) + i] = B[m, i, c]
            SF[m, 8 * (8 + p) + i] = cE[m, level, i]
            RF[m, i] = bc[m, i]
    fac = np.empty(nt + 1)
    f = 1.0
    for n in range(nt + 1):
        fac[n] = f
        f *= omega / (n + 1)
    return SF, RF, RT, W, fac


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
def apply_input(W, p, u, out):
    """out = W u (the input's rate)."""
    for c in range(p):
        a = 0.0
        for d in range(p):
            a += W[c, d] * u[d]
        out[c] = a


@njit(cache=True, inline="always")
def _column_sum(X, m, k_const, k_input, k_state, p, u, w, out):
    """out = X[m] applied to ``[1, u, w]``: its constant column, then the p input and the 8 state columns.

    Column indices ``k_const``, ``k_input + c``, ``k_state + j`` of ``X[m]``
    (8 rows each); every row adds its terms in that order.
    """
    o = 8 * k_const
    s0 = X[m, o]
    s1 = X[m, o + 1]
    s2 = X[m, o + 2]
    s3 = X[m, o + 3]
    s4 = X[m, o + 4]
    s5 = X[m, o + 5]
    s6 = X[m, o + 6]
    s7 = X[m, o + 7]
    for c in range(p):
        x = u[c]
        o = 8 * (k_input + c)
        s0 += X[m, o] * x
        s1 += X[m, o + 1] * x
        s2 += X[m, o + 2] * x
        s3 += X[m, o + 3] * x
        s4 += X[m, o + 4] * x
        s5 += X[m, o + 5] * x
        s6 += X[m, o + 6] * x
        s7 += X[m, o + 7] * x
    for j in range(8):
        x = w[j]
        o = 8 * (k_state + j)
        s0 += X[m, o] * x
        s1 += X[m, o + 1] * x
        s2 += X[m, o + 2] * x
        s3 += X[m, o + 3] * x
        s4 += X[m, o + 4] * x
        s5 += X[m, o + 5] * x
        s6 += X[m, o + 6] * x
        s7 += X[m, o + 7] * x
    out[0] = s0
    out[1] = s1
    out[2] = s2
    out[3] = s3
    out[4] = s4
    out[5] = s5
    out[6] = s6
    out[7] = s7


@njit(cache=True, inline="always")
def step(SF, m, p, w, u, out):
    """out = E w + G u + cE: the exact full step of mode ``m`` (``SF[m]`` columns ``[E | G | cE]``)."""
    _column_sum(SF, m, 8 + p, 8, 0, p, u, w, out)


@njit(cache=True, inline="always")
def rate(RF, m, p, w, u, out):
    """out = A w + B u + b_const: the rate of the state (``RF[m]`` columns ``[b_const | B | A]``)."""
    _column_sum(RF, m, 0, 1, 1 + p, p, u, w, out)


@njit(cache=True, inline="always")
def rate_row(RF, m, p, row, w, u):
    """Row ``row`` of the state rate A w + B u + b_const."""
    s = RF[m, row]
    for c in range(p):
        s += RF[m, 8 * (1 + c) + row] * u[c]
    for j in range(8):
        s += RF[m, 8 * (1 + p + j) + row] * w[j]
    return s


@njit(cache=True, inline="always")
def matrix_step(SF, m, M, tmp):
    """M <- E M (the tangent matrix over a full step; ``E`` is the first 8 columns of ``SF[m]``)."""
    for c in range(8):
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        s3 = 0.0
        s4 = 0.0
        s5 = 0.0
        s6 = 0.0
        s7 = 0.0
        for j in range(8):
            x = M[j, c]
            o = 8 * j
            s0 += SF[m, o] * x
            s1 += SF[m, o + 1] * x
            s2 += SF[m, o + 2] * x
            s3 += SF[m, o + 3] * x
            s4 += SF[m, o + 4] * x
            s5 += SF[m, o + 5] * x
            s6 += SF[m, o + 6] * x
            s7 += SF[m, o + 7] * x
        tmp[c, 0] = s0
        tmp[c, 1] = s1
        tmp[c, 2] = s2
        tmp[c, 3] = s3
        tmp[c, 4] = s4
        tmp[c, 5] = s5
        tmp[c, 6] = s6
        tmp[c, 7] = s7
    for i in range(8):
        for c in range(8):
            M[i, c] = tmp[c, i]


@njit(cache=True, inline="always")
def vector_step(SF, m, tan, tmp):
    """Column 0 of ``tan`` <- E times it (a tangent vector over a full step)."""
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    s3 = 0.0
    s4 = 0.0
    s5 = 0.0
    s6 = 0.0
    s7 = 0.0
    for j in range(8):
        x = tan[j, 0]
        o = 8 * j
        s0 += SF[m, o] * x
        s1 += SF[m, o + 1] * x
        s2 += SF[m, o + 2] * x
        s3 += SF[m, o + 3] * x
        s4 += SF[m, o + 4] * x
        s5 += SF[m, o + 5] * x
        s6 += SF[m, o + 6] * x
        s7 += SF[m, o + 7] * x
    tan[0, 0] = s0
    tan[1, 0] = s1
    tan[2, 0] = s2
    tan[3, 0] = s3
    tan[4, 0] = s4
    tan[5, 0] = s5
    tan[6, 0] = s6
    tan[7, 0] = s7


@njit(cache=True, inline="always")
def taylor_advance(RF, W, m, p, nt, w0, u0, tau, out, yu, tu):
    """out = w(tau) from (w0, u0) on the exact flow, by its Taylor series summed forwards.

    Terms ``tau^k Z^(k-1) f / k!`` of the augmented system ``Z`` (state and
    input; the input part in ``yu`` and ``tu``, p numbers each) are added
    until two in a row are below 1e-17 of the sum, at most ``nt``: a short
    partial step (most of them, up to a lift-off) needs far fewer than a
    full one.  Each term's rate rows are ``0 + B y_u + A y`` summed in that
    order, its position rows the previous term's rates (the ``[0 I]`` rows).
    """
    o_b = 8
    o_a = 8 * (1 + p)
    # f = A w0 + B u0 + b_const
    r0 = RF[m, 0]
    r1 = RF[m, 1]
    r2 = RF[m, 2]
    r3 = RF[m, 3]
    r4 = RF[m, 4]
    r5 = RF[m, 5]
    r6 = RF[m, 6]
    r7 = RF[m, 7]
    for c in range(p):
        x = u0[c]
        o = o_b + 8 * c
        r0 += RF[m, o] * x
        r1 += RF[m, o + 1] * x
        r2 += RF[m, o + 2] * x
        r3 += RF[m, o + 3] * x
        r4 += RF[m, o + 4] * x
        r5 += RF[m, o + 5] * x
        r6 += RF[m, o + 6] * x
        r7 += RF[m, o + 7] * x
    for j in range(8):
        x = w0[j]
        o = o_a + 8 * j
        r0 += RF[m, o] * x
        r1 += RF[m, o + 1] * x
        r2 += RF[m, o + 2] * x
        r3 += RF[m, o + 3] * x
        r4 += RF[m, o + 4] * x
        r5 += RF[m, o + 5] * x
        r6 += RF[m, o + 6] * x
        r7 += RF[m, o + 7] * x
    y0 = tau * r0
    y1 = tau * r1
    y2 = tau * r2
    y3 = tau * r3
    y4 = tau * r4
    y5 = tau * r5
    y6 = tau * r6
    y7 = tau * r7
    o0 = w0[0] + y0
    o1 = w0[1] + y1
    o2 = w0[2] + y2
    o3 = w0[3] + y3
    o4 = w0[4] + y4
    o5 = w0[5] + y5
    o6 = w0[6] + y6
    o7 = w0[7] + y7
    scale = max(0.0, abs(o0))
    scale = max(scale, abs(o1))
    scale = max(scale, abs(o2))
    scale = max(scale, abs(o3))
    scale = max(scale, abs(o4))
    scale = max(scale, abs(o5))
    scale = max(scale, abs(o6))
    scale = max(scale, abs(o7))
    for c in range(p):
        a = 0.0
        for d in range(p):
            a += W[c, d] * u0[d]
        yu[c] = tau * a
    small = 0
    for k in range(2, nt + 1):
        r = tau / k
        t4 = 0.0
        t5 = 0.0
        t6 = 0.0
        t7 = 0.0
        for c in range(p):
            x = yu[c]
            o = o_b + 8 * c
            t4 += RF[m, o + 4] * x
            t5 += RF[m, o + 5] * x
            t6 += RF[m, o + 6] * x
            t7 += RF[m, o + 7] * x
        for j in range(8):
            x = y0 if j == 0 else y1 if j == 1 else y2 if j == 2 else y3 if j == 3 else \
                y4 if j == 4 else y5 if j == 5 else y6 if j == 6 else y7
            o = o_a + 8 * j
            t4 += RF[m, o + 4] * x
            t5 += RF[m, o + 5] * x
            t6 += RF[m, o + 6] * x
            t7 += RF[m, o + 7] * x
        for c in range(p):
            a = 0.0
            for d in range(p):
                a += W[c, d] * yu[d]
            tu[c] = r * a
        for c in range(p):
            yu[c] = tu[c]
        y0 = r * y4
        y1 = r * y5
        y2 = r * y6
        y3 = r * y7
        y4 = r * t4
        y5 = r * t5
        y6 = r * t6
        y7 = r * t7
        o0 += y0
        o1 += y1
        o2 += y2
        o3 += y3
        o4 += y4
        o5 += y5
        o6 += y6
        o7 += y7
        size = max(0.0, abs(y0))
        size = max(size, abs(y1))
        size = max(size, abs(y2))
        size = max(size, abs(y3))
        size = max(size, abs(y4))
        size = max(size, abs(y5))
        size = max(size, abs(y6))
        size = max(size, abs(y7))
        small = small + 1 if size <= 1e-17 * scale else 0
        if small == 2:
            break
    out[0] = o0
    out[1] = o1
    out[2] = o2
    out[3] = o3
    out[4] = o4
    out[5] = o5
    out[6] = o6
    out[7] = o7


@njit(cache=True, inline="always")
def taylor_linear(RF, m, p, nt, tan, col, tau):
    """Column ``col`` of ``tan`` <- expm(A tau) times it, by the Taylor series summed forwards.

    For tangents over a partial step.  Stops when two terms in a row are
    below 1e-17 of the sum, at most ``nt``; each term's rate rows are
    ``0 + A y`` summed in order, its position rows the previous term's rates.
    """
    o_a = 8 * (1 + p)
    y0 = tan[0, col]
    y1 = tan[1, col]
    y2 = tan[2, col]
    y3 = tan[3, col]
    y4 = tan[4, col]
    y5 = tan[5, col]
    y6 = tan[6, col]
    y7 = tan[7, col]
    o0 = y0
    o1 = y1
    o2 = y2
    o3 = y3
    o4 = y4
    o5 = y5
    o6 = y6
    o7 = y7
    scale = max(0.0, abs(y0))
    scale = max(scale, abs(y1))
    scale = max(scale, abs(y2))
    scale = max(scale, abs(y3))
    scale = max(scale, abs(y4))
    scale = max(scale, abs(y5))
    scale = max(scale, abs(y6))
    scale = max(scale, abs(y7))
    floor = 1e-17 * max(scale, 1e-300)
    small = 0
    for k in range(1, nt + 1):
        r = tau / k
        t4 = 0.0
        t5 = 0.0
        t6 = 0.0
        t7 = 0.0
        for j in range(8):
            x = y0 if j == 0 else y1 if j == 1 else y2 if j == 2 else y3 if j == 3 else \
                y4 if j == 4 else y5 if j == 5 else y6 if j == 6 else y7
            o = o_a + 8 * j
            t4 += RF[m, o + 4] * x
            t5 += RF[m, o + 5] * x
            t6 += RF[m, o + 6] * x
            t7 += RF[m, o + 7] * x
        y0 = r * y4
        y1 = r * y5
        y2 = r * y6
        y3 = r * y7
        y4 = r * t4
        y5 = r * t5
        y6 = r * t6
        y7 = r * t7
        o0 += y0
        o1 += y1
        o2 += y2
        o3 += y3
        o4 += y4
        o5 += y5
        o6 += y6
        o7 += y7
        size = max(0.0, abs(y0))
        size = max(size, abs(y1))
        size = max(size, abs(y2))
        size = max(size, abs(y3))
        size = max(size, abs(y4))
        size = max(size, abs(y5))
        size = max(size, abs(y6))
        size = max(size, abs(y7))
        small = small + 1 if size <= floor else 0
        if small == 2:
            break
    tan[0, col] = o0
    tan[1, col] = o1
    tan[2, col] = o2
    tan[3, col] = o3
    tan[4, col] = o4
    tan[5, col] = o5
    tan[6, col] = o6
    tan[7, col] = o7


@njit(cache=True, inline="always")
def state_coefficients(AT, RT, m, p, nt, row, w0, fw, fu, coef):
    """Taylor coefficients in s of ``w_row(t0 + s)``, given the rates ``fw`` of w and ``fu = W u`` of u.

    ``coef[n + 1] = 0 + sum_c RT[., c, n] fu[c] + sum_j AT[., j, n] fw[j]``,
    every order's terms added in that order (vectorised across the orders).
    """
    coef[0] = w0[row]
    for n in range(nt):
        coef[n + 1] = 0.0
    for c in range(p):
        x = fu[c]
        for n in range(nt):
            coef[n + 1] += RT[m, row, c, n] * x
    for j in range(8):
        x = fw[j]
        for n in range(nt):
            coef[n + 1] += AT[m, row, j, n] * x


@njit(cache=True, inline="always")
def road_coefficients(kind, fac, C, wheel, u0, nt, rc):
    """Taylor coefficients ``rc[n] = C[wheel] . W^n u0 / n!`` of the road under ``wheel``.

    Closed forms: a harmonic road's derivatives cycle through (a, b, -a, -b)
    times ``fac[n] = omega^n / n!``, ``a = C u0`` its value and ``b`` its
    quadrature; a ramp's polynomial is its value and slope.
    """
    if kind == KIND_HARMONIC:
        a = C[wheel, 0] * u0[0] + C[wheel, 1] * u0[1]
        b = C[wheel, 0] * u0[1] - C[wheel, 1] * u0[0]
        for n in range(nt + 1):
            r = n % 4
            rc[n] = fac[n] * (a if r == 0 else b if r == 1 else -a if r == 2 else -b)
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


@njit(cache=True, _nrt=False)
def _evaluate8(coef, nt, xs, fs, ds):
    """:func:`evaluate`'s value and first derivative at the eight points ``xs``, lane by lane.

    Each lane runs exactly :func:`evaluate`'s Horner recurrences (the same
    rounded operations), the eight of them side by side: eight points cost
    about what one does, the recurrences being latency-bound.  (Out of
    line: LLVM's SLP vectoriser packs the lanes in a function of their own,
    not inside the root finder.)
    """
    c = coef[nt]
    p0 = c
    d0 = 0.0
    x0 = xs[0]
    p1 = c
    d1 = 0.0
    x1 = xs[1]
    p2 = c
    d2 = 0.0
    x2 = xs[2]
    p3 = c
    d3 = 0.0
    x3 = xs[3]
    p4 = c
    d4 = 0.0
    x4 = xs[4]
    p5 = c
    d5 = 0.0
    x5 = xs[5]
    p6 = c
    d6 = 0.0
    x6 = xs[6]
    p7 = c
    d7 = 0.0
    x7 = xs[7]
    for k in range(nt - 1, -1, -1):
        c = coef[k]
        d0 = d0 * x0 + p0
        p0 = p0 * x0 + c
        d1 = d1 * x1 + p1
        p1 = p1 * x1 + c
        d2 = d2 * x2 + p2
        p2 = p2 * x2 + c
        d3 = d3 * x3 + p3
        p3 = p3 * x3 + c
        d4 = d4 * x4 + p4
        p4 = p4 * x4 + c
        d5 = d5 * x5 + p5
        p5 = p5 * x5 + c
        d6 = d6 * x6 + p6
        p6 = p6 * x6 + c
        d7 = d7 * x7 + p7
        p7 = p7 * x7 + c
    fs[0] = p0
    ds[0] = d0
    fs[1] = p1
    ds[1] = d1
    fs[2] = p2
    ds[2] = d2
    fs[3] = p3
    ds[3] = d3
    fs[4] = p4
    ds[4] = d4
    fs[5] = p5
    ds[5] = d5
    fs[6] = p6
    ds[6] = d6
    fs[7] = p7
    ds[7] = d7


@njit(cache=True, inline="always")
def bracket_root(coef, nt, order, a, b, a_negative, x0, xs, fs, ds):
    """Root of the polynomial (order 0) or of its derivative (order 1) in [a, b].

    The sign at ``a`` is ``a_negative``; the opposite sign holds at ``b``.
    Newton from ``x0``, safeguarded by bisection; returns the bracket end on
    ``b``'s side of the root, at most ``ROOT_TOL`` from it.

    Once Newton has had to bisect -- typically it hit the root itself, ``f =
    0``, then keeps pointing at the bracket end it put there while bisection
    closes in on it from the other side, twenty-odd evaluations -- the
    iteration runs on speculation (order 0): the next seven points it would
    visit if it kept bisecting from the side its last point fell on are
    evaluated together with the current one (:func:`_evaluate8`), and the
    iteration is replayed on them, point by point, for as long as it does
    visit them.  Every decision is taken on the very values the one-point
    iteration computes, so the result is the same to the last bit.
    ``xs, fs, ds`` (8,) are scratch.
    """
    x = x0 if a < x0 < b else 0.5 * (a + b)
    it = 0
    batch = False
    last_a = True
    while it < 200:
        if batch and order == 0:
            xs[0] = x
            if last_a:  # a moves up to each point: bisect towards b
                for lane in range(1, 8):
                    xs[lane] = 0.5 * (xs[lane - 1] + b)
            else:  # b moves down to each point
                for lane in range(1, 8):
                    xs[lane] = 0.5 * (a + xs[lane - 1])
            _evaluate8(coef, nt, xs, fs, ds)
            n_lanes = 8
        else:
            val, d1, d2 = evaluate(coef, nt, x)
            xs[0] = x
            if order == 0:
                fs[0] = val
                ds[0] = d1
            else:
                fs[0] = d1
                ds[0] = d2
            n_lanes = 1
        for lane in range(n_lanes):
            if lane > 0 and not (xs[lane] == x):
                break
            if it == 200:
                return b
            it += 1
            f = fs[lane]
            df = ds[lane]
            on_a_side = (f < 0.0) == a_negative
            last_a = on_a_side
            if on_a_side:
                a = x
            else:
                b = x
            if b - a <= ROOT_TOL:
                return b
            if df != 0.0:
                xn = x - f / df
            else:
                xn = 0.5 * (a + b)
            if not (a < xn < b):
                xn = 0.5 * (a + b)
                batch = True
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
def hermite_hull(p0, v0, a0, p1, v1, a1, tau):
    """Bounds ``(lo, hi)`` of the quintic Hermite interpolant on [0, tau], with a rounding margin.

    The interpolant lies in the convex hull of its Bernstein coefficients
    ``p0, p0 + t v0/5, p0 + 2 t v0/5 + t^2 a0/20`` and the mirrored three at
    the end, so no value :func:`quintic_extremum` returns leaves
    ``[lo, hi]`` (the margin, 1e-12 of the magnitudes, is far above its
    rounding): a decision that the bounds settle needs no estimate.
    """
    t1 = 0.2 * tau * v0
    t2 = 0.05 * tau * tau * a0
    s1 = 0.2 * tau * v1
    s2 = 0.05 * tau * tau * a1
    b1 = p0 + t1
    b2 = p0 + 2.0 * t1 + t2
    b3 = p1 - 2.0 * s1 + s2
    b4 = p1 - s1
    margin = 1e-12 * (abs(p0) + abs(p1) + 5.0 * (abs(t1) + abs(s1)) + 20.0 * (abs(t2) + abs(s2)))
    hi = max(max(max(p0, p1), max(b1, b2)), max(b3, b4)) + margin
    lo = min(min(min(p0, p1), min(b1, b2)), min(b3, b4)) - margin
    return lo, hi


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
