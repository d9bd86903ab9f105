"""Ride and road-holding metrics of a time response: what an engineer compares designs on.

* **tyre force** per wheel, ``F_i = W_i - kt (x_i - x_ri)`` on the road and 0
  in the air [N]; its minimum; the dynamic load coefficient
  ``DLC = std(F_i) / W_i``; the airborne fraction and the longest airborne
  interval (from the located events);
* **suspension travel** per side, ``d1 = x - x1 + b1 phi``, ``d2 = x - x2 - b2 phi``
  (extension positive, from static) [m]: maximum and RMS, and the fraction of
  time beyond a rattle-space limit;
* **body acceleration**: vertical ``x''`` [m/s^2] and roll ``phi''`` [rad/s^2],
  RMS and ISO 2631-1 frequency-weighted RMS (``Wk`` vertical, ``We``
  rotational), and the vertical vibration dose value ``VDV`` [m/s^1.75].

Accelerations are the exact rates of the contact mode in force at each
sample (no differentiation of sampled data); the response must be sampled
at equal intervals, at 250 Hz or more, for the weightings.

:func:`acceleration_spectra` gives the one-sided power spectral densities
(Welch) of the body's vertical and roll acceleration, raw and weighted, and
:func:`ride_report` everything the dashboard's ride view draws and exports:
the traces, the metrics and the spectra of one run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..drive import MIN_SAMPLE_RATE
from ..model import mode_systems, ramp_forcing
from ..params import Road, check_real
from ..solver import DrivenProfile, TimeResponse
from .weighting import vdv, weighted

__all__ = ["METRICS", "AccelerationSpectra", "RideMetrics", "RideReport", "acceleration_spectra",
           "accelerations", "ride_metrics", "ride_report", "suspension_travel", "tyre_forces", "welch_psd"]

#: Metric names, units and one-line definitions (for tables, the CLI and the dashboard).
METRICS: dict[str, tuple[str, str]] = {
    "rms_body_acc": ("m/s²", "RMS of the body's vertical acceleration at the mass centre"),
    "weighted_rms_body_acc": ("m/s²", "the same, ISO 2631-1 Wk weighted (what a seated person feels)"),
    "rms_roll_acc": ("rad/s²", "RMS of the body's roll acceleration"),
    "weighted_rms_roll_acc": ("rad/s²", "the same, ISO 2631-1 We (rotational) weighted"),
    "vdv_body": ("m/s^1.75", "vibration dose value of the Wk-weighted vertical acceleration "
                             "(shocks count more)"),
    "dlc": ("-", "dynamic load coefficient: std of the tyre force over the static load, per wheel"),
    "min_tyre_force": ("N", "smallest tyre force per wheel; 0 when the wheel leaves the road"),
    "airborne_fraction": ("-", "fraction of the time each wheel is in the air"),
    "longest_airborne": ("s", "longest single flight of each wheel"),
    "max_travel": ("m", "largest suspension deflection from static, per side"),
    "rms_travel": ("m", "RMS suspension deflection from static, per side"),
    "travel_exceeded": ("-", "fraction of the time the deflection is beyond the rattle-space limit, "
                             "per side"),
}


def _sample_rate(resp: TimeResponse) -> float:
    """The response's sample rate [Hz]: equal intervals, at least :data:`~halfcar.drive.MIN_SAMPLE_RATE`.

    The ISO 2631-1 weightings reach 100 Hz; a coarser record folds the
    motion's harmonics (a wheel's lift-off and landing make many) onto the low
    frequencies that the weightings weigh most: at 20 Hz the weighted roll
    RMS came out twice the true value.  At 250 Hz the weighted metrics are
    within about 1e-4 of their limit as the rate grows.
    """
    dt = np.diff(resp.t)
    if dt.size == 0 or np.ptp(dt) > 1e-6 * dt.mean():
        raise ValueError("ride metrics need a time response sampled at equal intervals")
    fs = float(1.0 / dt.mean())
    if fs < MIN_SAMPLE_RATE * (1.0 - 1e-9):
        t_end = float(resp.t[-1] - resp.t[0])
        raise ValueError(
            f"ride metrics need a time response sampled at {MIN_SAMPLE_RATE:g} Hz or more, got {fs:.4g} Hz "
            f"(the ISO 2631-1 weightings reach 100 Hz): simulate with samples >= "
            f"{math.ceil(MIN_SAMPLE_RATE * t_end) + 1} over these {t_end:g} s"
        )
    return fs


def accelerations(resp: TimeResponse) -> NDArray[np.float64]:
    """Exact ``q''`` at every sample [m/s^2, rad/s^2], shape (n, 4): the rates of the mode in force."""
    v = resp.vehicle
    states = np.column_stack([resp.q, resp.q_dot])
    modes = resp.airborne[:, 0].astype(np.int64) + 2 * resp.airborne[:, 1].astype(np.int64)
    road = resp.road
    if isinstance(road, Road):
        systems = mode_systems(v, road.y01, road.y02, *road.wheel_phases(resp.road_phase))
        th = road.omega * resp.t
        forcing = (systems.b_sin[modes] * np.sin(th)[:, None] + systems.b_cos[modes] * np.cos(th)[:, None])
    elif isinstance(road, DrivenProfile):
        systems = mode_systems(v, 0.0, 0.0)
        B, _ = ramp_forcing(v)
        forcing = np.zeros((modes.size, 8))
        for wheel in range(2):  # a wheel on the road feels kt r / m
            forcing[:, 6 + wheel] = B[modes, 6 + wheel, wheel] * resp.xr[:, wheel]
    else:
        raise TypeError(f"unknown road {type(road).__name__}")
    rates = forcing + systems.b_const[modes]
    for m in np.unique(modes):  # one matrix product per contact mode
        rows = modes == m
        rates[rows] += states[rows] @ systems.A[m].T
    return rates[:, 4:]


def tyre_forces(resp: TimeResponse) -> NDArray[np.float64]:
    """Tyre force per wheel at every sample [N], shape (n, 2): ``W_i - kt (x_i - x_ri)``, 0 in the air."""
    v = resp.vehicle
    loads = np.array(v.static_loads)
    force = loads[None, :] - v.kt * (resp.q[:, 2:4] - resp.xr)
    return np.where(resp.airborne, 0.0, np.maximum(force, 0.0))


def suspension_travel(resp: TimeResponse) -> NDArray[np.float64]:
    """Suspension deflection from static per side [m], shape (n, 2): ``x - x_i -+ b_i phi`` (extension +)."""
    v = resp.vehicle
    x, phi, x1, x2 = resp.q.T
    return np.column_stack([x - x1 + v.b1 * phi, x - x2 - v.b2 * phi])


@dataclass(frozen=True)
class RideMetrics:
    """Ride and road-holding metrics of one time response (see the module docstring for definitions).

    Attributes
    ----------
    rms_body_acc, weighted_rms_body_acc : float
        [m/s^2].
    rms_roll_acc, weighted_rms_roll_acc : float
        [rad/s^2].
    vdv_body : float
        [m/s^1.75].
    dlc : ndarray, shape (2,)
        [-], left and right.
    min_tyre_force : ndarray, shape (2,)
        [N].
    airborne_fraction : ndarray, shape (2,)
        [-].
    longest_airborne : ndarray, shape (2,)
        [s].
    max_travel, rms_travel : ndarray, shape (2,)
        [m].
    rattle_space : float
        the travel limit the exceedance is counted against [m] (inf: none).
    travel_exceeded : ndarray, shape (2,)
        fraction of the time beyond it [-].
    duration : float
        the time the metrics are taken over [s].
    """

    rms_body_acc: float
    weighted_rms_body_acc: float
    rms_roll_acc: float
    weighted_rms_roll_acc: float
    vdv_body: float
    dlc: NDArray[np.float64]
    min_tyre_force: NDArray[np.float64]
    airborne_fraction: NDArray[np.float64]
    longest_airborne: NDArray[np.float64]
    max_travel: NDArray[np.float64]
    rms_travel: NDArray[np.float64]
    rattle_space: float
    travel_exceeded: NDArray[np.float64]
    duration: float

    def as_dict(self) -> dict[str, float | list[float]]:
        """Plain numbers, keyed as :data:`METRICS` (pairs as [left, right])."""
        out: dict[str, float | list[float]] = {}
        for name in METRICS:
            value = getattr(self, name)
            out[name] = [float(x) for x in value] if isinstance(value, np.ndarray) else float(value)
        return out


@dataclass(frozen=True)
class _Signals:
    """The sampled signals the metrics are taken of, over one window."""

    fs: float
    acc: NDArray[np.float64]  # (n, 2): x'', phi''
    aw: NDArray[np.float64]  # (n, 2): through Wk and We
    forces: NDArray[np.float64]  # (n, 2)
    travel: NDArray[np.float64]  # (n, 2)


def _signals(resp: TimeResponse, window: NDArray[np.bool_] | slice = slice(None)) -> _Signals:
    fs = _sample_rate(resp)
    acc = np.ascontiguousarray(accelerations(resp)[window, :2])
    aw = np.column_stack([weighted(acc[:, 0], fs, "Wk"), weighted(acc[:, 1], fs, "We")])
    return _Signals(fs, acc, aw, tyre_forces(resp)[window], suspension_travel(resp)[window])


def _rattle(rattle_space: float) -> float:
    return float(rattle_space) if rattle_space == np.inf else check_real(
        "rattle_space", rattle_space, (0.0, False, 10.0, True, "m"))


def _metrics(resp: TimeResponse, sig: _Signals, rattle: float, t_from: float) -> RideMetrics:
    loads = np.array(resp.vehicle.static_loads)
    longest = np.array([max((b - max(a, t_from) for a, b in resp.airborne_intervals(w) if b > t_from),
                            default=0.0) for w in (1, 2)])
    return RideMetrics(
        rms_body_acc=float(np.sqrt(np.mean(sig.acc[:, 0] ** 2))),
        weighted_rms_body_acc=float(np.sqrt(np.mean(sig.aw[:, 0] ** 2))),
        rms_roll_acc=float(np.sqrt(np.mean(sig.acc[:, 1] ** 2))),
        weighted_rms_roll_acc=float(np.sqrt(np.mean(sig.aw[:, 1] ** 2))),
        vdv_body=vdv(sig.aw[:, 0], sig.fs),
        dlc=sig.forces.std(axis=0) / loads,
        min_tyre_force=sig.forces.min(axis=0),
        airborne_fraction=np.array([resp.airborne_fraction(w, t_from) for w in (1, 2)]),
        longest_airborne=longest,
        max_travel=np.abs(sig.travel).max(axis=0),
        rms_travel=np.sqrt(np.mean(sig.travel**2, axis=0)),
        rattle_space=rattle,
        travel_exceeded=(np.abs(sig.travel) > rattle).mean(axis=0),
        duration=float(resp.t[-1]) - t_from,
    )


def ride_metrics(resp: TimeResponse, *, rattle_space: float = np.inf, t_from: float = 0.0) -> RideMetrics:
    """The ride and road-holding metrics of ``resp`` over ``[t_from, t_end]``.

    Parameters
    ----------
    resp : TimeResponse
        sampled at equal intervals (a drive, or a simulate).
    rattle_space : float
        suspension travel limit [m] for :attr:`RideMetrics.travel_exceeded`; inf for none.
    t_from : float
        start of the window [s] (e.g. after a transient).
    """
    rattle = _rattle(rattle_space)
    t_end = float(resp.t[-1])
    t_from = check_real("t_from", t_from, (0.0, True, t_end, False, "s"))
    return _metrics(resp, _signals(resp, resp.t >= t_from - 1e-12), rattle, t_from)


# --- spectra and the whole report of one run -------------------------------------------------------

#: Welch segment length of :func:`acceleration_spectra` [s] (0.125 Hz resolution), and the shortest
#: zero-padded FFT [s] (a smooth curve also from a short run).
SPECTRUM_SEGMENT, SPECTRUM_PADDED = 8.0, 4.0


@dataclass(frozen=True)
class AccelerationSpectra:
    """One-sided power spectral densities of the body's accelerations (Welch, Hann window, 50 % overlap).

    Attributes
    ----------
    frequency : ndarray, shape (k,)
        [Hz], from 0 to the Nyquist frequency.
    body, body_weighted : ndarray, shape (k,)
        PSD of the vertical acceleration ``x''``, raw and ISO 2631-1 ``Wk`` weighted [(m/s^2)^2/Hz].
    roll, roll_weighted : ndarray, shape (k,)
        PSD of the roll acceleration ``phi''``, raw and ``We`` weighted [(rad/s^2)^2/Hz].
    resolution : float
        the frequency resolution of the segments [Hz] (the bins may be finer: zero padding).

    The integral of each PSD over frequency is the mean square of its signal
    (Parseval), so ``sqrt(∫ body_weighted df)`` is the weighted RMS up to the
    windowing.
    """

    frequency: NDArray[np.float64]
    body: NDArray[np.float64]
    body_weighted: NDArray[np.float64]
    roll: NDArray[np.float64]
    roll_weighted: NDArray[np.float64]
    resolution: float


def _window(resp: TimeResponse, t_from: float) -> NDArray[np.bool_]:
    t_end = float(resp.t[-1])
    t_from = check_real("t_from", t_from, (0.0, True, t_end, False, "s"))
    return resp.t >= t_from - 1e-12


def _segment(segment: float) -> float:
    return check_real("segment", segment, (0.0, False, 1e4, True, "s"))


def welch_psd(signals: NDArray[np.float64], fs: float, nperseg: int,
              nfft: int | None = None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One-sided PSDs of the rows of ``signals`` by Welch's method: Hann window, 50 % overlap.

    ``scipy.signal.welch`` (imported here, when a spectrum is asked for: importing
    halfcar does not load scipy.signal, about a second at start-up on a busy machine).

    Parameters
    ----------
    signals : ndarray, shape (k, n)
        equally spaced samples [any unit u].
    fs : float
        sample rate [Hz].
    nperseg : int
        samples per segment (at most n).
    nfft : int, optional
        FFT length (zero padding), at least ``nperseg``.

    Returns
    -------
    frequency [Hz], shape (nfft // 2 + 1,); psd [u^2/Hz], shape (k, nfft // 2 + 1)
    """
    from scipy.signal import welch

    x = np.atleast_2d(np.asarray(signals, dtype=float))
    return welch(x, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, nfft=nfft,
                 detrend=False, scaling="density", axis=-1)


def _spectra(sig: _Signals, segment: float) -> AccelerationSpectra:
    fs, acc, aw = sig.fs, sig.acc, sig.aw
    n = acc.shape[0]
    nperseg = int(min(n, max(16, round(segment * fs))))
    nfft = max(nperseg, 2 ** math.ceil(math.log2(SPECTRUM_PADDED * fs)))
    signals = np.column_stack([acc[:, 0], aw[:, 0], acc[:, 1], aw[:, 1]]).T
    f, psd = welch_psd(signals, fs, nperseg, nfft)
    return AccelerationSpectra(frequency=f, body=psd[0], body_weighted=psd[1], roll=psd[2],
                               roll_weighted=psd[3], resolution=fs / nperseg)


def acceleration_spectra(resp: TimeResponse, *, t_from: float = 0.0,
                         segment: float = SPECTRUM_SEGMENT) -> AccelerationSpectra:
    """PSDs of the body's vertical and roll acceleration over ``[t_from, t_end]``, raw and weighted.

    Parameters
    ----------
    resp : TimeResponse
        sampled at equal intervals.
    t_from : float
        start of the window [s].
    segment : float
        Welch segment length [s] (the whole window when it is shorter).
    """
    return _spectra(_signals(resp, _window(resp, t_from)), _segment(segment))


@dataclass(frozen=True)
class RideReport:
    """Everything of one run the ride view draws and exports: traces, metrics, spectra.

    Attributes
    ----------
    t : ndarray, shape (n,)
        [s].
    road : ndarray, shape (n, 2)
        road under the left and right wheel [m].
    tyre_force : ndarray, shape (n, 2)
        [N] (:func:`tyre_forces`).
    static_load : ndarray, shape (2,)
        the static tyre loads ``W1, W2`` [N].
    travel : ndarray, shape (n, 2)
        suspension travel from static [m] (:func:`suspension_travel`).
    acceleration : ndarray, shape (n, 2)
        ``x''`` [m/s^2] and ``phi''`` [rad/s^2].
    weighted : ndarray, shape (n, 2)
        the same through ``Wk`` and ``We``.
    airborne : ndarray of bool, shape (n, 2)
        per wheel, in the air at the sample.
    intervals : tuple of two lists of (float, float)
        each wheel's airborne intervals [s], from the located events.
    metrics : RideMetrics
    spectra : AccelerationSpectra
    """

    t: NDArray[np.float64]
    road: NDArray[np.float64]
    tyre_force: NDArray[np.float64]
    static_load: NDArray[np.float64]
    travel: NDArray[np.float64]
    acceleration: NDArray[np.float64]
    weighted: NDArray[np.float64]
    airborne: NDArray[np.bool_]
    intervals: tuple[list[tuple[float, float]], list[tuple[float, float]]]
    metrics: RideMetrics
    spectra: AccelerationSpectra

    def columns(self) -> dict[str, NDArray]:
        """Columns ``t, xr1, xr2, F1, F2, d1, d2, x_ddot, phi_ddot, x_ddot_wk, phi_ddot_we, I1, I2``.

        SI units (N, m, m/s^2, rad/s^2); ``I1``/``I2`` are the lift-off
        indicators of the time response (0 in contact, 0.05 / -0.05 in the air).
        """
        return {
            "t": self.t,
            "xr1": self.road[:, 0], "xr2": self.road[:, 1],
            "F1": self.tyre_force[:, 0], "F2": self.tyre_force[:, 1],
            "d1": self.travel[:, 0], "d2": self.travel[:, 1],
            "x_ddot": self.acceleration[:, 0], "phi_ddot": self.acceleration[:, 1],
            "x_ddot_wk": self.weighted[:, 0], "phi_ddot_we": self.weighted[:, 1],
            "I1": np.where(self.airborne[:, 0], 0.05, 0.0), "I2": np.where(self.airborne[:, 1], -0.05, 0.0),
        }


def ride_report(resp: TimeResponse, *, rattle_space: float = np.inf, t_from: float = 0.0,
                segment: float = SPECTRUM_SEGMENT) -> RideReport:
    """The ride view's report of ``resp``: traces, :func:`ride_metrics`, :func:`acceleration_spectra`.

    The traces are over the whole run; the metrics and spectra over ``[t_from, t_end]``
    (the same numbers as :func:`ride_metrics` and :func:`acceleration_spectra` give).
    """
    rattle = _rattle(rattle_space)
    segment = _segment(segment)
    window = _window(resp, t_from)
    whole = _signals(resp)
    part = whole if window.all() else _signals(resp, window)
    return RideReport(
        t=resp.t, road=resp.xr, tyre_force=whole.forces, static_load=np.array(resp.vehicle.static_loads),
        travel=whole.travel, acceleration=whole.acc, weighted=whole.aw, airborne=resp.airborne,
        intervals=(resp.airborne_intervals(1), resp.airborne_intervals(2)),
        metrics=_metrics(resp, part, rattle, float(t_from)),
        spectra=_spectra(part, segment),
    )
