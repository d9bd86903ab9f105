"""The exact flow inside one contact mode: run data, steps, Taylor series and their coefficients (numba).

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
