"""Lift-off and touch-down inside a step: detection and location (numba).

The tyre gap ``g_i = x_i - x_ri - x_Ti`` is, inside a step, a polynomial in
the time since the step's start: the Taylor series of ``x_i`` minus that of
the road (both converged to 1e-18), with exact derivatives.  A sign change at
the step ends, or a local extremum of the gap that crosses zero between them
(the root of ``g'``), is located by a safeguarded Newton iteration to
``ROOT_TOL`` seconds.

When both wheels are flagged in one step, only the first switch matters (the
step is cut there and the other wheel is looked for again from it).  The
wheel estimated to switch first is located first; the other is located only
if its gap polynomial cannot be *proved* to keep clear of zero until then
(:func:`clear_until`) -- so the outcome is the one of locating both.
"""

from __future__ import annotations

from numba import njit

from .roots import bracket_root, evaluate, hermite_hull, hermite_root, quintic_extremum
from .series import road_coefficients, state_coefficients


@njit(cache=True, inline="always")
def may_switch(airborne, g1, gd0, gd1, tol):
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
def far_from_zero(airborne, g0, gd0, g1, gd1, tau, gdd0, gdd1):
    """Whether a gap that turns inside a step stays clearly on its side: no switch to look for.

    The quintic Hermite interpolant from the gap, its rate and its
    acceleration at both ends (all exact) estimates the turning value to
    O((rho h)^6) of its bulge; only an estimate within a quarter of the bulge
    ``|g''| tau^2 / 8`` of zero is located exactly.  Most turning points --
    a tyre unloading and loading again, far from lifting -- stop here, most
    of them on the interpolant's bounds alone (:func:`.roots.hermite_hull`).
    """
    bulge = 0.125 * max(abs(gdd0), abs(gdd1)) * tau * tau
    lo, hi = hermite_hull(g0, gd0, gdd0, g1, gd1, gdd1, tau)
    if airborne == 0:
        if hi < -0.25 * bulge:
            return True
        if lo >= -0.25 * bulge:
            return False
    else:
        if lo > 0.25 * bulge:
            return True
        if hi <= 0.25 * bulge:
            return False
    est = quintic_extremum(g0, gd0, gdd0, g1, gd1, gdd1, tau)
    if airborne == 0:
        return est < -0.25 * bulge
    return est > 0.25 * bulge


@njit(cache=True, inline="always")
def gap_polynomial(kind, wheel, mode, p, AT, RT, fac, C, nt, xT, w0, u0, fw, fu, coef, rc):
    """Taylor coefficients of the gap of ``wheel`` from (w0, u0), given the rates ``fw`` and ``fu = W u0``."""
    state_coefficients(AT, RT, mode, p, nt, 2 + wheel, w0, fw, fu, coef)
    road_coefficients(kind, fac, C, wheel, u0, nt, rc)
    for n in range(nt + 1):
        coef[n] -= rc[n]
    coef[0] -= xT[wheel]


@njit(cache=True, inline="always")
def locate_root(airborne, crossed, coef, nt, tau, g0, g1, gd0, gd1, tol, xs, fs, ds):
    """Time after the step's start of the first contact switch of a gap polynomial in [0, tau], or -1.

    ``crossed``: :func:`may_switch` found the gap on the other side at the
    end (else it turns inside the step); ``g0, g1, gd0, gd1`` are the gap and
    its rate at the step ends (for the initial guesses); ``xs, fs, ds`` (8,) are scratch.
    """
    # In contact the gap starts negative; in the air it starts non-negative.
    start_negative = airborne == 0
    end = tau
    start = 0.0
    if crossed:
        # Right after a switch the gap sits at zero within rounding, and the
        # polynomial may put s = 0 on the wrong side: the switch just made
        # would be found again.  If the gap is moving away from zero, start
        # the bracket where it is clearly on its own side.  (The polynomial
        # and its rate at s = 0 are its first two coefficients.)
        g_start = coef[0]
        gd_start = coef[1]
        clear = g_start < -tol if start_negative else g_start >= tol
        moving_away = gd_start < 0.0 if start_negative else gd_start > 0.0
        if not clear and moving_away:
            d = 4.0 * tol / abs(gd_start)
            if d < tau:
                g_d, _, _ = evaluate(coef, nt, d)
                if (g_d < -tol) if start_negative else (g_d >= tol):
                    start = d
    if not crossed:
        # The gap turns inside the step: does its extremum cross zero?
        end = bracket_root(coef, nt, 1, 0.0, tau, not start_negative, tau * gd0 / (gd0 - gd1), xs, fs, ds)
        gm, _, _ = evaluate(coef, nt, end)
        if (gm < tol) if start_negative else (gm >= -tol):
            return -1.0
        guess = 0.5 * end
    else:
        guess = hermite_root(g0, gd0, g1, gd1, tau)
    return bracket_root(coef, nt, 0, start, end, start_negative, guess, xs, fs, ds)


@njit(cache=True, inline="always")
def clear_until(coef, nt, airborne, T):
    """Whether the gap polynomial provably stays on its starting side over [0, T], clear of rounding.

    Then :func:`locate_root` cannot return a time up to ``T - 1e-14``: every
    point its bracket can end on, or its Newton iteration converge at, has
    the gap on the far side or within ``1e-14 |g'|`` of zero.  Sufficient
    test: the gap is monotone on [0, T] (a bound on ``g'``), and its value at
    the end that is nearest zero, with a margin above the rounding of a
    Horner evaluation (``1e-13 sum |c_n| T^n``) and of the Newton test
    (``1e-13 sum n |c_n| T^(n-1)``), is on the starting side.
    """
    c1 = coef[1]
    c2 = coef[2]
    mag = abs(coef[0]) + abs(c1) * T
    slope = abs(c1)
    rest = 0.0
    tn1 = T  # T^(n-1)
    for n in range(2, nt + 1):
        a = abs(coef[n])
        term = n * a * tn1
        slope += term
        if n >= 3:
            rest += term
        tn1 *= T
        mag += a * tn1
    lin_lo = min(c1, c1 + 2.0 * c2 * T)
    lin_hi = max(c1, c1 + 2.0 * c2 * T)
    margin = 1e-13 * (mag + slope)
    if lin_lo - rest > 1e-12 * slope:  # increasing: the largest value at T, the smallest at 0
        g_hi, _, _ = evaluate(coef, nt, T)
        g_lo = coef[0]
    elif lin_hi + rest < -1e-12 * slope:  # decreasing
        g_hi = coef[0]
        g_lo, _, _ = evaluate(coef, nt, T)
    else:
        return False
    if airborne == 0:
        return g_hi + margin < 0.0
    return g_lo - margin > 0.0


@njit(cache=True, _nrt=False)
def locate_event(kind, mode, flags, ends, RF, AT, RT, W, fac, C, xT, nt, tau, w0, u0, coef, fw, fu, rc, xs, fs, ds,
                 tol):
    """The first contact switch in a step whose end values flagged a wheel: ``(s, wheel)`` or ``(-1, -1)``.

    ``flags[i]`` is :func:`may_switch`'s verdict for wheel i (0 after the
    turning test cleared it), ``ends[i]`` its gap and gap rate at both ends
    ``(g0, g1, gd0, gd1)``.  The result is the one of locating every flagged
    wheel and keeping the earliest (wheel 0 on a tie); a second wheel is
    skipped only when :func:`clear_until` proves it switches later.
    ``coef`` (nt + 1,) receives the gap polynomials; ``fw`` (8,), ``fu`` (p,),
    ``rc`` (nt + 1,) and ``xs, fs, ds`` (8,) are scratch (separate arrays, not
    views: a view costs two atomic reference counts).
    """
    p = W.shape[0]
    # fw = A w0 + B u0 + b_const, fu = W u0 (as in rate / apply_input)
    for i in range(8):
        s = RF[mode, i]
        for c in range(p):
            s += RF[mode, 8 * (1 + c) + i] * u0[c]
        for j in range(8):
            s += RF[mode, 8 * (1 + p + j) + i] * w0[j]
        fw[i] = s
    for c in range(p):
        a = 0.0
        for d in range(p):
            a += W[c, d] * u0[d]
        fu[c] = a
    # Locate first the wheel estimated to switch first: a crossing one before a turning one,
    # of two crossing ones the earlier linear estimate.
    first = 0
    if flags[0] == 0:
        first = 1
    elif flags[1] != 0:
        if flags[1] < flags[0]:
            first = 1
        elif flags[0] == 1 and flags[1] == 1:
            e0 = ends[0, 0] / (ends[0, 0] - ends[0, 1])
            e1 = ends[1, 0] / (ends[1, 0] - ends[1, 1])
            if e1 < e0:
                first = 1
    s0 = -1.0
    s1 = -1.0
    for k in range(2):
        wheel = first if k == 0 else 1 - first
        if flags[wheel] == 0:
            continue
        airborne = (mode >> wheel) & 1
        gap_polynomial(kind, wheel, mode, p, AT, RT, fac, C, nt, xT, w0, u0, fw, fu, coef, rc)
        if k == 1:
            other = s0 if first == 0 else s1
            if other >= 0.0:
                T = other * (1.0 + 1e-15) + 1e-13
                if T < tau and clear_until(coef, nt, airborne, T):
                    continue
        s = locate_root(airborne, flags[wheel] == 1, coef, nt, tau, ends[wheel, 0], ends[wheel, 1],
                        ends[wheel, 2], ends[wheel, 3], tol, xs, fs, ds)
        if wheel == 0:
            s0 = s
        else:
            s1 = s
    if s1 >= 0.0 and (s0 < 0.0 or s1 < s0):
        return s1, 1
    if s0 >= 0.0:
        return s0, 0
    return -1.0, -1
