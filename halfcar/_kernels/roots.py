"""Polynomials in one variable on a step: evaluation, bracketed roots, Hermite bounds (numba).

The gap of a tyre and the rate of a coordinate over a step are polynomials
in the time ``s`` into the step (their Taylor coefficients come from
:mod:`.series`); events and extrema are where they cross zero.  Everything
here is arithmetic on coefficients and end values, in a fixed order, so the
located times are reproducible to the last bit.
"""

from __future__ import annotations

from numba import njit

#: Absolute tolerance on located event and extremum times [s].
ROOT_TOL = 1e-12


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
