"""ISO 2631-1 frequency weightings of whole-body vibration (the standard's filter definition).

No maintained Python package implements them for Python 3.11 (the one found,
``phonometry``, needs Python >= 3.13), so the analogue filters of
ISO 2631-1:1997 Annex A (identical to ISO 8041-1 Table 2) are written out:

    H(s) = H_h(s) H_l(s) H_t(s) H_s(s)

* band limiting: ``H_h = s^2 / (s^2 + w1 s / Q1 + w1^2)``,
  ``H_l = w2^2 / (s^2 + w2 s / Q1 + w2^2)``, ``Q1 = 1 / sqrt(2)``;
* acceleration-velocity transition:
  ``H_t = (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2)``;
* upward step: ``H_s = (w5 / w6)^2 (1 + s / (Q5 w5) + s^2 / w5^2) / (1 + s / (Q6 w6) + s^2 / w6^2)``.

``Wk`` weights vertical acceleration at the seat, ``We`` rotational
(roll) acceleration, ``Wd`` horizontal acceleration.  The tests check the
magnitudes against the standard's tabulated design values (ISO 8041-1 Annex B).

Signals are weighted in the frequency domain (zero-padded FFT times the
exact analogue ``H(j 2 pi f)``), so the weighting is the standard's filter up
to the Nyquist frequency, with no bilinear-transform warping.  The padding
covers the filter's whole impulse response (:func:`settling_time`, ~17 s for
all three: the 0.4 Hz high-pass), so the result is the filter run on the
record from rest, whatever the record's length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.fft
from numpy.typing import ArrayLike, NDArray

__all__ = ["WEIGHTINGS", "Weighting", "settling_time", "vdv", "weighted", "weighted_rms",
           "weighting_response"]


@dataclass(frozen=True)
class Weighting:
    """Parameters of one ISO 2631-1 weighting [Hz, -]; ``f5 = f6 = inf`` means no upward step."""

    name: str
    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float = math.inf
    q5: float = 1.0
    f6: float = math.inf
    q6: float = 1.0


#: ISO 2631-1:1997 Table A.1.
WEIGHTINGS: dict[str, Weighting] = {
    "Wk": Weighting("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wd": Weighting("Wd", 0.4, 100.0, 2.0, 2.0, 0.63),
    "We": Weighting("We", 0.4, 100.0, 1.0, 1.0, 0.63),
}


def _weighting(name: str) -> Weighting:
    if name not in WEIGHTINGS:
        raise ValueError(f"`weighting` must be one of {', '.join(WEIGHTINGS)}, got {name!r}")
    return WEIGHTINGS[name]


def weighting_response(name: str, frequency: ArrayLike) -> NDArray[np.complex128]:
    """``H(j 2 pi f)`` of weighting ``name`` ("Wk", "Wd", "We") at ``frequency`` [Hz]."""
    w = _weighting(name)
    f = np.asarray(frequency, dtype=float)
    s = 2j * np.pi * f
    q1 = 1.0 / math.sqrt(2.0)
    w1, w2, w3, w4 = (2.0 * math.pi * x for x in (w.f1, w.f2, w.f3, w.f4))
    with np.errstate(divide="ignore", invalid="ignore"):
        h = s**2 / (s**2 + w1 * s / q1 + w1**2)
        h = h * w2**2 / (s**2 + w2 * s / q1 + w2**2)
        h = h * (1.0 + s / w3) / (1.0 + s / (w.q4 * w4) + (s / w4) ** 2)
        if math.isfinite(w.f5):
            w5, w6 = 2.0 * math.pi * w.f5, 2.0 * math.pi * w.f6
            step = (1.0 + s / (w.q5 * w5) + (s / w5) ** 2) / (1.0 + s / (w.q6 * w6) + (s / w6) ** 2)
            h = h * (w5 / w6) ** 2 * step
    return np.where(f == 0.0, 0.0, h)


def settling_time(name: str, decades: float = 13.0) -> float:
    """Time [s] in which the impulse response of weighting ``name`` decays by ``10^-decades``.

    From its slowest pole: the poles of each second-order factor of ``H(s)``.
    """
    w = _weighting(name)
    q1 = 1.0 / math.sqrt(2.0)
    w1, w2, w4 = (2.0 * math.pi * x for x in (w.f1, w.f2, w.f4))
    factors = [[1.0, w1 / q1, w1**2], [1.0, w2 / q1, w2**2], [1.0 / w4**2, 1.0 / (w.q4 * w4), 1.0]]
    if math.isfinite(w.f6):
        w6 = 2.0 * math.pi * w.f6
        factors.append([1.0 / w6**2, 1.0 / (w.q6 * w6), 1.0])
    decay = min(float(-np.roots(f).real.max()) for f in factors)
    return decades * math.log(10.0) / decay


def weighted(signal: ArrayLike, sample_rate: float, name: str) -> NDArray[np.float64]:
    """The signal (equally spaced samples at ``sample_rate`` [Hz]) through weighting ``name``.

    Frequency domain, zero-padded by the filter's :func:`settling_time` (to a
    length the FFT is fast at), so its response does not wrap around: the
    filter run on the record from rest.
    """
    a = np.asarray(signal, dtype=float)
    n = a.size
    size = scipy.fft.next_fast_len(n + math.ceil(settling_time(name) * sample_rate) + 1, real=True)
    spectrum = np.fft.rfft(a, n=size)
    f = np.fft.rfftfreq(size, d=1.0 / sample_rate)
    return np.fft.irfft(spectrum * weighting_response(name, f), n=size)[:n]


def weighted_rms(signal: ArrayLike, sample_rate: float, name: str) -> float:
    """RMS of the weighted signal (ISO 2631-1 eq. 1) [units of the signal]."""
    aw = weighted(signal, sample_rate, name)
    return float(np.sqrt(np.mean(aw**2)))


def vdv(weighted_signal: ArrayLike, sample_rate: float) -> float:
    """Vibration dose value ``(integral a_w^4 dt)^(1/4)`` [m/s^1.75] (ISO 2631-1 eq. 9)."""
    aw = np.asarray(weighted_signal, dtype=float)
    return float((np.sum(aw**4) / sample_rate) ** 0.25)
