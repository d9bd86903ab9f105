"""Lift-off and touch-down inside a step: detection and location (numba).

The tyre gap ``g_i = x_i - x_ri - x_Ti`` is, inside a step, a polynomial in
the time since the step's start: the Taylor series of ``x_i`` minus that of
the road (both converged to 1e-18), with exact derivatives.  A sign change at
the step ends, or a local extremum of the gap that crosses zero between them
(the root of ``g'``), is located by a safeguarded Newton iteration to
``ROOT_TOL`` seconds.
"""

from __future__ import annotations

from numba import njit

from .series import (
    bracket_root,
    evaluate,
    hermite_root,
    quintic_extremum,
    rate,
    road_coefficients,
    state_coefficients,
)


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
    a tyre unloading and loading again, far from lifting -- stop here.
    """
    est = quintic_extremum(g0, gd0, gdd0, g1, gd1, gdd1, tau)
    bulge = 0.125 * max(abs(gdd0), abs(gdd1)) * tau * tau
    if airborne == 0:
        return est < -0.25 * bulge
    return est > 0.25 * bulge


@njit(cache=True, inline="always")
def gap_polynomial(kind, omega, wheel, mode, A, B, bc, Apow, R, C, nt, xT, w0, u0, fw, fu, coef, rc):
    """Taylor coefficients of the gap of ``wheel`` from (w0, u0); ``fu`` must hold ``W u0``."""
    rate(A, B, bc, mode, w0, u0, fw)
    state_coefficients(Apow, R, mode, nt, 2 + wheel, w0, fw, fu, coef)
    road_coefficients(kind, omega, C, wheel, u0, nt, rc)
    for n in range(nt + 1):
        coef[n] -= rc[n]
    coef[0] -= xT[wheel]


@njit(cache=True)
def locate_switch(kind, omega, wheel, mode, crossed, A, B, bc, Apow, R, C, nt, xT, tau, w0, u0, fw, fu, coef, rc,
                  g0, g1, gd0, gd1, tol):
    """Time after the step's start of the first contact switch of ``wheel`` in [0, tau], or -1.

    Called only when :func:`may_switch` flagged the step; ``g0, g1, gd0, gd1``
    are the gap and its rate at the step ends (for the initial guesses).
    """
    airborne = (mode >> wheel) & 1
    gap_polynomial(kind, omega, wheel, mode, A, B, bc, Apow, R, C, nt, xT, w0, u0, fw, fu, coef, rc)
    # In contact the gap starts negative; in the air it starts non-negative.
    start_negative = airborne == 0
    end = tau
    start = 0.0
    if crossed:
        # Right after a switch the gap sits at zero within rounding, and the
        # polynomial may put s = 0 on the wrong side: the switch just made
        # would be found again.  If the gap is moving away from zero, start
        # the bracket where it is clearly on its own side.
        g_start, gd_start, _ = evaluate(coef, nt, 0.0)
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
        end = bracket_root(coef, nt, 1, 0.0, tau, not start_negative, tau * gd0 / (gd0 - gd1))
        gm, _, _ = evaluate(coef, nt, end)
        if (gm < tol) if start_negative else (gm >= -tol):
            return -1.0
        guess = 0.5 * end
    else:
        guess = hermite_root(g0, gd0, g1, gd1, tau)
    return bracket_root(coef, nt, 0, start, end, start_negative, guess)
