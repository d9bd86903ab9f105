"""Roads beyond the sine: ISO 8608 random profiles, bumps, potholes, measured profiles.

A :class:`RoadProfile` is the road elevation under the left and right wheel
track as a function of distance along the lane; driven at a constant speed it
becomes the road input in time under each wheel.  Between samples the
profile is linear (first-order hold), which keeps the motion inside each
contact mode exactly solvable (see :func:`halfcar.drive.drive`).

ISO 8608 classes.  The displacement PSD is ``Gd(n) = Gd(n0) (n / n0)^-w``
with ``n0 = 0.1`` cycles/m and waviness ``w = 2``; the class's geometric-mean
``Gd(n0)`` is 16e-6 m^3 for A and four times more per class, up to H
(262144e-6 m^3).  Profiles are synthesised as a sum of harmonics on the FFT
grid ``n_k = k / L`` (amplitudes ``sqrt(2 Gd(n_k) / L)``, random phases from the
seed), from ``1/L`` to the Nyquist frequency ``1/(2 dx)``.

Two tracks.  ``"identical"``: the same profile under both wheels (no roll
input); ``"independent"``: independent phases; ``"correlated"``: the
isotropic-surface model (Robson, 1979, *The application of isotropy in road
surface modelling*, J. Sound Vib. 63): the coherence between parallel tracks a
distance ``b`` apart is ``gamma(n) = 2^(1-nu) / Gamma(nu) a^nu K_nu(a)``,
``a = 2 pi n b``, ``nu = w / 2`` -- for ``w = 2``, ``gamma = a K_1(a)`` (Kamash and
Robson, 1978).  The right track's harmonic is ``gamma`` times the left one's
plus ``sqrt(1 - gamma^2)`` times an independent one.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.special
from numpy.typing import ArrayLike, NDArray

from .params import TRACK_WIDTH, check_int, check_real

__all__ = [
    "ISO8608_CLASSES",
    "ISO8608_N0",
    "TRACKS",
    "RoadProfile",
    "bump_profile",
    "iso8608_profile",
    "iso8608_psd",
    "isotropic_coherence",
    "pothole_profile",
    "profile_from_csv",
]

#: Reference spatial frequency of ISO 8608 [cycles/m].
ISO8608_N0 = 0.1
#: Geometric-mean Gd(n0) of each ISO 8608 class [m^3]: A = 16e-6, four times more per class.
ISO8608_CLASSES: dict[str, float] = {c: 16e-6 * 4.0**i for i, c in enumerate("ABCDEFGH")}
#: How the right track relates to the left one.
TRACKS = ("identical", "independent", "correlated")
#: Most samples in one profile.
MAX_PROFILE_SAMPLES = 2_000_000


@dataclass(frozen=True)
class RoadProfile:
    """Road elevation under the left and right wheel track along the lane.

    Attributes
    ----------
    distance : ndarray, shape (n,)
        distance along the lane, strictly increasing, starting at 0 [m].
    left, right : ndarray, shape (n,)
        elevation under the left and right wheel [m].
    description : str
        what the profile is (for titles and CSV headers).
    """

    distance: NDArray[np.float64]
    left: NDArray[np.float64]
    right: NDArray[np.float64]
    description: str = "road profile"

    def __post_init__(self) -> None:
        d = np.ascontiguousarray(self.distance, dtype=float)
        zl = np.ascontiguousarray(self.left, dtype=float)
        zr = np.ascontiguousarray(self.right, dtype=float)
        if d.ndim != 1 or not 2 <= d.size <= MAX_PROFILE_SAMPLES:
            raise ValueError(f"a road profile needs 2 to {MAX_PROFILE_SAMPLES} samples, got {d.size}")
        if zl.shape != d.shape or zr.shape != d.shape:
            raise ValueError("`left` and `right` must have one elevation per `distance` sample")
        if not (np.all(np.isfinite(d)) and np.all(np.isfinite(zl)) and np.all(np.isfinite(zr))):
            raise ValueError("a road profile must be finite (no NaN or inf)")
        if np.any(np.diff(d) <= 0):
            raise ValueError("`distance` must be strictly increasing [m]")
        if np.abs(np.concatenate([zl, zr])).max() > 10.0:
            raise ValueError("road elevations must be within +-10 m")
        object.__setattr__(self, "distance", d - d[0])
        object.__setattr__(self, "left", zl)
        object.__setattr__(self, "right", zr)

    @property
    def length(self) -> float:
        """Length of the profile [m]."""
        return float(self.distance[-1])

    @property
    def uniform(self) -> bool:
        """Whether the samples are equally spaced (to 1e-9 relative)."""
        dx = np.diff(self.distance)
        return bool(np.ptp(dx) <= 1e-9 * dx.mean())

    def duration(self, speed: float) -> float:
        """Time to drive the profile at ``speed`` [km/h] -> [s]."""
        return self.length / (check_real("speed", speed, SPEED_BOX) / 3.6)

    def to_csv(self) -> str:
        """``distance,z_left,z_right`` [m], one row per sample (full precision)."""
        rows = [f"{d!r},{a!r},{b!r}" for d, a, b in zip(self.distance.tolist(), self.left.tolist(),
                                                        self.right.tolist(), strict=True)]
        return "distance,z_left,z_right\n" + "\n".join(rows) + "\n"


#: Accepted vehicle speeds: (lower, inclusive, upper, inclusive, unit).
SPEED_BOX = (0.0, False, 500.0, True, "km/h")
_LENGTH_BOX = (0.0, False, 1e5, True, "m")
_DX_BOX = (1e-4, True, 10.0, True, "m")
#: Samples a bump or pothole needs at least over its length.
EVENT_SAMPLES = 8


def iso8608_psd(road_class: str, n: ArrayLike, waviness: float = 2.0) -> NDArray[np.float64]:
    """``Gd(n) = Gd(n0) (n / n0)^-w`` of an ISO 8608 class [m^3], ``n`` in cycles/m."""
    return _class_gd(road_class) * (np.asarray(n, dtype=float) / ISO8608_N0) ** (-waviness)


def _class_gd(road_class: str) -> float:
    key = str(road_class).strip().upper()
    if key not in ISO8608_CLASSES:
        raise ValueError(f"`road_class` must be one of {', '.join(ISO8608_CLASSES)}, got {road_class!r}")
    return ISO8608_CLASSES[key]


def isotropic_coherence(n: ArrayLike, track_width: float, waviness: float = 2.0) -> NDArray[np.float64]:
    """Coherence of two parallel tracks ``track_width`` apart on an isotropic road (Robson 1979).

    ``gamma(n) = 2^(1-nu) / Gamma(nu) a^nu K_nu(a)``, ``a = 2 pi n b``, ``nu = w / 2``;
    1 at ``n = 0``, falling to 0 for wavelengths much shorter than the track.
    """
    nu = 0.5 * waviness
    a = 2.0 * np.pi * np.asarray(n, dtype=float) * track_width
    with np.errstate(invalid="ignore", over="ignore"):
        g = 2.0 ** (1.0 - nu) / scipy.special.gamma(nu) * a**nu * scipy.special.kv(nu, a)
    return np.where(a > 0, np.nan_to_num(g, nan=0.0), 1.0)


def iso8608_profile(
    road_class: str,
    length: float = 1000.0,
    dx: float = 0.05,
    seed: int = 0,
    tracks: str = "identical",
    *,
    track_width: float = TRACK_WIDTH,
    waviness: float = 2.0,
) -> RoadProfile:
    """A random road profile of an ISO 8608 class, reproducible by ``seed``.

    Parameters
    ----------
    road_class : str
        "A" (very good) to "H" (very poor).
    length : float
        length of the profile [m], (0, 1e5].
    dx : float
        sample spacing [m], [1e-4, 10].
    seed : int
        random seed (0 to 2^32 - 1): the same seed gives the same road.
    tracks : {"identical", "independent", "correlated"}
        how the right track relates to the left (module docstring).
    track_width : float
        distance between the wheel tracks [m] (for ``"correlated"``).
    waviness : float
        the PSD exponent ``w`` (ISO 8608: 2).

    Returns
    -------
    RoadProfile
        periodic over ``length``, shifted so that the two tracks start at a
        mean elevation 0 (each keeps its own height: their difference is the
        random process's, not forced to 0 at the start).
    """
    gd0 = _class_gd(road_class)
    length = check_real("length", length, _LENGTH_BOX)
    dx = check_real("dx", dx, _DX_BOX)
    seed = check_int("seed", seed, 0, 2**32 - 1)
    waviness = check_real("waviness", waviness, (1.0, True, 4.0, True, "-"))
    track_width = check_real("track_width", track_width, (0.0, False, 20.0, True, "m"))
    if tracks not in TRACKS:
        raise ValueError(f"`tracks` must be one of {', '.join(TRACKS)}, got {tracks!r}")
    count = round(length / dx)
    if count + 1 > MAX_PROFILE_SAMPLES:
        raise ValueError(f"`length` / `dx` = {count} samples, over the limit of {MAX_PROFILE_SAMPLES}")
    if count < 8:
        raise ValueError(f"`length` / `dx` must give at least 8 samples, got {count}")
    rng = np.random.default_rng(seed)
    n = np.fft.rfftfreq(count, d=dx)[1:]  # k / L, k = 1 .. Nyquist
    amplitude = np.sqrt(2.0 * gd0 * (n / ISO8608_N0) ** (-waviness) / (count * dx))
    left_h = amplitude * np.exp(2j * np.pi * rng.random(n.size))
    if tracks == "identical":
        right_h = left_h
    else:
        other = amplitude * np.exp(2j * np.pi * rng.random(n.size))
        if tracks == "independent":
            right_h = other
        else:
            gamma = isotropic_coherence(n, track_width, waviness)
            right_h = gamma * left_h + np.sqrt(np.clip(1.0 - gamma**2, 0.0, 1.0)) * other
    x = dx * np.arange(count + 1)
    left = _synthesise(left_h, count)
    right = left if tracks == "identical" else _synthesise(right_h, count)
    # One shift for both tracks: their difference (the roll input) stays the random process's own.
    shift = 0.5 * (left[0] + right[0])
    left, right = left - shift, right - shift
    description = (f"ISO 8608 class {str(road_class).strip().upper()}, {length:g} m, dx {dx:g} m, "
                   f"seed {seed}, {tracks} tracks")
    return RoadProfile(distance=x, left=left, right=right, description=description)


def _synthesise(harmonics: NDArray[np.complex128], count: int) -> NDArray[np.float64]:
    """``sum_k A_k cos(2 pi n_k x + phi_k)`` on ``x = 0, dx, ..., count dx`` by an inverse FFT (periodic)."""
    spectrum = np.zeros(count // 2 + 1, dtype=complex)
    spectrum[1:] = harmonics * (count / 2.0)
    if count % 2 == 0:
        spectrum[-1] *= 2.0  # the Nyquist bin has no conjugate partner
    z = np.fft.irfft(spectrum, n=count)
    return np.append(z, z[0])  # periodic: the last sample closes the period


def _event(length: float, size: float, dx: float, wheels: str, lead_in: float, lead_out: float,
           sign: float, what: str) -> RoadProfile:
    length = check_real("length", length, (0.0, False, 100.0, True, "m"))
    size = check_real("height" if sign > 0 else "depth", size, (0.0, True, 1.0, True, "m"))
    dx = check_real("dx", dx, _DX_BOX)
    lead_in = check_real("lead_in", lead_in, (0.0, True, 1e4, True, "m"))
    lead_out = check_real("lead_out", lead_out, (0.0, True, 1e4, True, "m"))
    if wheels not in ("both", "left", "right"):
        raise ValueError(f"`wheels` must be 'both', 'left' or 'right', got {wheels!r}")
    if dx > length / EVENT_SAMPLES:
        raise ValueError(f"`dx` = {dx:g} m does not resolve the event: at most `length` / {EVENT_SAMPLES} = "
                         f"{length / EVENT_SAMPLES:g} m")
    total = lead_in + length + lead_out
    count = math.ceil(total / dx - 1e-9)
    if count + 1 > MAX_PROFILE_SAMPLES:
        raise ValueError(f"the event needs {count + 1} samples, over the limit of {MAX_PROFILE_SAMPLES}")
    x = np.linspace(0.0, count * dx, count + 1)
    # The event's ends and its top fall on samples: the first-order hold reproduces them exactly.
    # (A grid point a rounding away from one of them would leave a segment of ~1e-16 m.)
    marks = np.array([lead_in, lead_in + 0.5 * length, lead_in + length])
    near = np.any(np.abs(x[:, None] - marks[None, :]) <= 1e-9 * dx, axis=1)
    x = np.union1d(x[~near], marks)
    s = (x - lead_in) / length
    inside = (s >= 0.0) & (s <= 1.0)
    z = np.where(inside, sign * size * 0.5 * (1.0 - np.cos(2.0 * np.pi * np.clip(s, 0.0, 1.0))), 0.0)
    zero = np.zeros_like(z)
    left = z if wheels in ("both", "left") else zero
    right = z if wheels in ("both", "right") else zero
    return RoadProfile(distance=x, left=left, right=right,
                       description=f"{what} {size:g} m over {length:g} m under {wheels} wheel(s)")


def bump_profile(length: float = 0.5, height: float = 0.05, dx: float = 0.01, wheels: str = "both", *,
                 lead_in: float = 5.0, lead_out: float = 20.0) -> RoadProfile:
    """A half-cosine bump ``h (1 - cos(2 pi s / L)) / 2`` of ``height`` [m] over ``length`` [m].

    ``lead_in`` [m] of flat road before it and ``lead_out`` after; ``wheels``
    "both", "left" or "right".
    """
    return _event(length, height, dx, wheels, lead_in, lead_out, 1.0, "half-cosine bump")


def pothole_profile(length: float = 0.5, depth: float = 0.05, dx: float = 0.01, wheels: str = "left", *,
                    lead_in: float = 5.0, lead_out: float = 20.0) -> RoadProfile:
    """A half-cosine pothole of ``depth`` [m] over ``length`` [m] (a bump turned down)."""
    return _event(length, depth, dx, wheels, lead_in, lead_out, -1.0, "half-cosine pothole")


def profile_from_csv(source: str | Path, description: str | None = None) -> RoadProfile:
    """A measured profile from CSV text or a file: columns ``distance,z_left,z_right`` [m].

    A header row is required; extra columns are ignored; blank lines and
    ``#`` comment lines (this package's own parameter headers) are skipped,
    as is a byte-order mark.  Errors name the row and the column.
    """
    text = source.read_text(encoding="utf-8-sig") if isinstance(source, Path) else str(source)
    if text and "\n" not in text and "," not in text and Path(text).is_file():
        text = Path(text).read_text(encoding="utf-8-sig")
    text = text.removeprefix("\ufeff")
    # Comment lines become blank ones (skipped below), so that row numbers stay the file's own.
    reader = enumerate(csv.reader("\n" if line.lstrip().startswith("#") else line
                                  for line in io.StringIO(text)), start=1)
    header: list[str] = []
    for _, row in reader:
        header = [h.strip().lower() for h in row]
        if any(header):
            break
    if not any(header):
        raise ValueError("the profile CSV is empty")
    need = ("distance", "z_left", "z_right")
    if any(name not in header for name in need):
        raise ValueError(f"the profile CSV needs the columns {','.join(need)}, got {','.join(header)}")
    cols = [header.index(name) for name in need]
    rows = []
    for line, row in reader:
        if not row or all(not cell.strip() for cell in row):
            continue
        try:
            rows.append([float(row[c]) for c in cols])
        except (ValueError, IndexError):
            raise ValueError(f"row {line} of the profile CSV is not three numbers: {row!r}") from None
    if len(rows) < 2:
        raise ValueError("the profile CSV needs at least 2 rows of data")
    data = np.array(rows)
    return RoadProfile(distance=data[:, 0], left=data[:, 1], right=data[:, 2],
                       description=description or "measured profile")
