"""Drivers over :func:`.integrate.integrate`: Newton on the stroboscopic map, sweeps over frequency (numba)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .integrate import STATUS_OK, TANGENT_MATRIX, TANGENT_NONE, contact_mode, integrate, run
from .series import KIND_HARMONIC, input_at, prepare

# A constant argument of a call between kernels is typed as a literal, and numba
# compiles the callee once more for each literal it is given: integrate, the
# largest kernel (~20 s to compile), was compiled six times (two thirds of a
# fresh install's compile time).  The callers pass these typed values instead,
# so that every caller links the one build that Python calls too.
_TRUE = np.bool_(True)
_FALSE = np.bool_(False)
_ZERO = np.int64(0)


@njit(cache=True, nogil=True)
def shoot(kind, omega, A, B, bc, E, cE, level, h, nt, AT, C, breaks, ub, xT, z0, n_periods, period, tol,
          max_iter, max_events, J_guess, use_guess, z, rec_w, rec_mode, tan, peaks, stop_peaks, air, out):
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
    p = C.shape[1]
    SF, RF, RT, W, fac = prepare(kind, omega, A, B, bc, E, cE, level, h, nt)
    u_start = np.empty(p)
    input_at(kind, omega, breaks, ub, 0, 0.0, u_start)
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
        integrate(kind, omega, SF, RF, RT, W, fac, AT, h, nt, C, breaks, ub, xT, zz,
                  np.int64(contact_mode(kind, omega, zz, C, u_start, xT)), 0.0, stops, _TRUE, rw, rm, ev_t,
                  ev_wheel, ev_kind, ev_w, max_events, np.int64(tangent), tn, _ZERO, lyap, pk, sp, ar, info)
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


@njit(cache=True, nogil=True)
def _sweep_one(i, omegas, A, B, bc, E, cE, levels, hs, nt, AT, C, xT,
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
    breaks = np.zeros(1)
    ub = np.zeros((1, C.shape[1]))
    run(KIND_HARMONIC, omegas[i], A, B, bc, E, cE, levels[i], hs[i], nt, AT, C, breaks, ub, xT,
        w_init[i], modes[i], t_windows[i], stops, False, rec_w, rec_mode,
        ev_t, ev_wheel, ev_kind, ev_w, max_events, TANGENT_NONE, tan, 0, lyap, peaks[i], stop_peaks,
        air[i], info[i])


@njit(cache=True, nogil=True)
def sweep(omegas, order, A, B, bc, E, cE, levels, hs, nt, AT, C, xT,
          w_init, modes, t_ends, t_windows, max_events, peaks, air, info):
    """Run :func:`run` for the frequencies ``omegas[order]``, one after the other; statistics over [t_window, t_end].

    ``w_init`` and ``modes`` (the initial state and its contact mode) are per
    frequency (leading axis).  Outputs are written at each frequency's own
    index, so that threads given disjoint ``order`` blocks can share the
    output arrays: the GIL is released, and :func:`halfcar.solver.steady_peaks`
    runs one block per thread.  (Python threads rather than numba's parallel
    layer: that layer's OpenMP runtime does not survive a fork, which gunicorn,
    Dash background jobs and Celery all do, and compiling a parallel loop took
    15 s of a fresh install.)
    """
    for idx in range(order.shape[0]):
        _sweep_one(order[idx], omegas, A, B, bc, E, cE, levels, hs, nt, AT, C, xT,
                   w_init, modes, t_ends, t_windows, max_events, peaks, air, info)
