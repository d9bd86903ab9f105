"""Regenerate the paper's Figs. 2-15 (Quy et al. 2025, section 3) as PNG and standalone HTML.

``python -m halfcar figures --out DIR [--only 2 9 14] [--format png html]``.

Each figure is built from the inputs the paper states, with the same figure
builders as the dashboard (:mod:`halfcar.figures`); this module computes the
results (engine) and writes the files, it draws nothing itself.  Where the
paper does not state an input, :data:`PAPER_FIGURES` says what we chose
(Fig. 14: p = 0.35, 0.40, 0.45, 0.50 on an equal road y0 = 0.1 m,
omega = 20 rad/s, the Fig. 4 road).

PNG export goes through kaleido 1.x, which drives a Chromium-based browser:
the system's Chromium (``/usr/bin/chromium``) unless ``BROWSER_PATH`` says
otherwise; nothing is downloaded.  HTML files embed plotly.js, so they open
offline.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import shutil
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import figures
from .analysis import (
    WAVELENGTHS,
    SweepResult,
    body_speed_bands,
    exceedance_bands,
    frequency_grid,
    linear_response,
    resonances,
    sweep,
    vehicle_speed,
)
from .params import TABLE1, Road
from .solver import TimeResponse, simulate
from .studies import P_VALUES, ROLL_INDEX, anti_roll_study, mass_centre_study, roll_time_series

__all__ = ["FIG14_P", "FIG14_ROAD", "FORMATS", "PAPER_FIGURES", "PaperFigure", "build", "write_figures"]

#: Output formats and their file suffixes.
FORMATS = {"png": ".png", "html": ".html"}
#: Fig. 14's mass-centre ratios and road (not stated in the paper: our choice).
FIG14_P = (0.35, 0.40, 0.45, 0.50)
FIG14_ROAD = Road.equal(0.1, 20.0)
#: Rollover limit of Figs. 12-13 [deg]: the danger zones are where roll exceeds it.
ROLLOVER_DEG = (7.0, 10.0)
#: PNG resolution factor (the figures' layout size times this).
PNG_SCALE = 2
_BROWSERS = ("/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome")


@dataclass(frozen=True)
class PaperFigure:
    """One figure of the paper: its number, title, the inputs used, and how to build it.

    Attributes
    ----------
    number : int
        the paper's figure number (2-15).
    title : str
        the paper's caption.
    inputs : str
        the inputs as the paper states them (and what we chose where it does not).
    build : callable
        ``build() -> plotly.graph_objects.Figure``.
    """

    number: int
    title: str
    inputs: str
    build: Callable[[], Any]

    @property
    def stem(self) -> str:
        """The file name without suffix: ``fig02`` ... ``fig15``."""
        return f"fig{self.number:02d}"


# --- the results (computed once per process) ----------------------------------------------


@functools.cache
def _time(y01: float, y02: float, omega: float, t_end: float = 5.0, samples: int = 2001) -> TimeResponse:
    return simulate(TABLE1, Road(y01=y01, y02=y02, omega=omega), t_end=t_end, samples=samples)


@functools.cache
def _sweep() -> SweepResult:
    """Figs. 9-12: Table 1, y0 = 0.1 m, 1-100 rad/s, 400 points (the paper's recipe)."""
    return sweep(TABLE1, 0.1, 0.1, frequency_grid())


def _danger(sw: SweepResult) -> np.ndarray:
    return exceedance_bands(sw.omega, sw.separation[:, ROLL_INDEX], math.radians(ROLLOVER_DEG[0]))


# --- the builders ---------------------------------------------------------------------------


def _fig2():
    return figures.time_response_figure(_time(0.01, 0.01, 8.0))


def _fig3():
    return figures.time_response_figure(_time(0.01, 0.02, 8.0))


def _fig4():
    return figures.time_response_figure(_time(0.1, 0.1, 20.0))


def _fig5():
    # an export keeps full resolution: no decimation for the browser
    return figures.phase_portrait_figure(_time(0.1, 0.1, 30.0, 10.0, 4001), "wheels",
                                         max_points=4001, max_points_3d=4001)


def _fig6():
    return figures.phase_portrait_figure(_time(0.1, 0.1, 30.0, 10.0, 4001), "body",
                                         max_points=4001, max_points_3d=4001)


def _fig7():
    return figures.linear_response_figure(linear_response(TABLE1, frequency_grid(1.0, 100.0, 2000)))


def _fig8():
    lin = linear_response(TABLE1, frequency_grid(1.0, 100.0, 2000), 1.0, 1.0)
    res = resonances(TABLE1, WAVELENGTHS)
    bands = body_speed_bands(TABLE1, 1.2, res.wavelengths)
    lines = vehicle_speed(lin.omega[:, None], res.wavelengths[None, :])
    return figures.resonance_speed_figure(lin, res, lines, bands)


def _fig9():
    return figures.frequency_response_figure(_sweep(), TABLE1, None, figures.NORMAL, ROLLOVER_DEG)


def _fig10():
    return figures.frequency_response_panel_figure(
        _sweep(), TABLE1, 2, title="Fig. 10 — left wheel x1/y0 with the static-compression line x_T1/y0"
    )


def _fig11():
    return figures.frequency_response_panel_figure(_sweep(), TABLE1, 0, title="Fig. 11 — body bounce x/y0")


def _fig12():
    sw = _sweep()
    return figures.frequency_response_panel_figure(
        sw, TABLE1, 1, rollover_deg=ROLLOVER_DEG, danger_zones=_danger(sw),
        title=f"Fig. 12 — roll φ/y0; danger zones: roll above {ROLLOVER_DEG[0]:g}°",
    )


def _fig13():
    study = anti_roll_study(TABLE1, (25000.0, 1000.0), 0.1)
    threshold = math.radians(ROLLOVER_DEG[0])
    return figures.roll_study_figure(
        study, study.danger_zones(threshold), threshold, rollover_deg=ROLLOVER_DEG,
        title="Fig. 13 — roll, kR = 25000 vs 1000 N m/rad, y0 = 0.1 m",
    )


def _fig14():
    return figures.roll_time_series_figure(roll_time_series(TABLE1, FIG14_P, FIG14_ROAD, 5.0, 2001))


def _fig15():
    study = mass_centre_study(TABLE1, P_VALUES, 0.1)
    return figures.peak_roll_figure(study, title="Fig. 15 — peak roll over 1–100 rad/s against p, y0 = 0.1 m")


_RUN = "from rest, 5 s, Table 1"
_SW = "Table 1, y0 = 0.1 m, ω = 1–100 rad/s (400 points), peak over the second half of each run"
#: The paper's Figs. 2-15 (Fig. 1 is the model sketch).
PAPER_FIGURES: dict[int, PaperFigure] = {
    f.number: f
    for f in (
        PaperFigure(2, "Time responses with the same amplitude of road excitation",
                    f"y0 = 0.01 m, ω = 8 rad/s, {_RUN}", _fig2),
        PaperFigure(3, "Time responses with different amplitudes of road excitation",
                    f"y01 = 0.01 m, y02 = 0.02 m, ω = 8 rad/s, {_RUN}", _fig3),
        PaperFigure(4, "Series of time responses in no-contact state",
                    f"y0 = 0.1 m, ω = 20 rad/s, {_RUN}; three planes with the indicators I1, I2", _fig4),
        PaperFigure(5, "Phase portraits of two tyres",
                    "y0 = 0.1 m, ω = 30 rad/s, from rest, 10 s; (a, b) steady window t ≥ 5 s, (c, d) 3-D",
                    _fig5),
        PaperFigure(6, "Phase portraits of body and roll motions",
                    "y0 = 0.1 m, ω = 30 rad/s, from rest, 10 s; (a, b) steady window t ≥ 5 s, (c, d) 3-D",
                    _fig6),
        PaperFigure(7, "Frequency domain of a half-car model for the in-contact assumption",
                    "Table 1, linear steady state x/y0, φ/y0, x1/y0, x2/y0, ω = 1–100 rad/s", _fig7),
        PaperFigure(8, "Identification of vehicle velocity to avoid resonance based on frequency response",
                    "Table 1, body x/y0 and eq. 13 speed lines for T = 1, 2, 4, 6, 8, 16, 20 m (eq. 14)",
                    _fig8),
        PaperFigure(9, "Frequency domain of a half-car system for the no-contact assumption", _SW, _fig9),
        PaperFigure(10, "Comparison of frequency domains of the right wheel",
                    f"{_SW}; left wheel x1/y0 (as the text says) with x_T1/y0", _fig10),
        PaperFigure(11, "A comparison of the vehicle body's frequency response", _SW, _fig11),
        PaperFigure(12, "Comparison of frequency domains of roll dynamics",
                    f"{_SW}; rollover band 7–10°, danger zones above 7°", _fig12),
        PaperFigure(13, "Comparison of the frequency domains of roll dynamics with low anti-roll stiffness",
                    f"{_SW}; kR = 1000 N m/rad against Table 1's 25000", _fig13),
        PaperFigure(14, "Roll angles following the length ratio",
                    "p = 0.35, 0.40, 0.45, 0.50 (our choice: not stated), y0 = 0.1 m, ω = 20 rad/s "
                    "(our choice), from rest, 5 s", _fig14),
        PaperFigure(15, "Roll motion in the frequency domain",
                    "p = 0.30–0.50 in steps of 0.01, y0 = 0.1 m, peak roll over ω = 1–100 rad/s, "
                    "with and without separation", _fig15),
    )
}


def build(number: int):
    """The paper's figure ``number`` (2-15) as a ``plotly.graph_objects.Figure``."""
    if number not in PAPER_FIGURES:
        raise ValueError(f"`figure` must be one of 2-15 (Fig. 1 is the model sketch), got {number!r}")
    return PAPER_FIGURES[number].build()


# --- writing --------------------------------------------------------------------------------


def browser_path() -> str | None:
    """The browser kaleido will use: ``$BROWSER_PATH``, else the system's Chromium (None: none found)."""
    env = os.environ.get("BROWSER_PATH")
    if env:
        return env
    for path in _BROWSERS:
        if os.access(path, os.X_OK):
            return path
    return shutil.which("chromium") or shutil.which("chromium-browser")


@contextlib.contextmanager
def _image_server() -> Iterator[None]:
    """One kaleido browser for all PNGs (instead of one per image), with the system's Chromium.

    MathJax is switched off (its default is a CDN script; our labels need no TeX).
    """
    import kaleido

    path = browser_path()
    if path is None:
        raise ValueError("PNG export needs Chromium (set BROWSER_PATH); none found")
    os.environ.setdefault("BROWSER_PATH", path)  # choreographer's lookup (kaleido 1.x)
    kaleido.start_sync_server(path=path, mathjax=False, silence_warnings=True)
    try:
        with warnings.catch_warnings():  # plotly passes its (empty) defaults to the running server
            warnings.filterwarnings("ignore", message="The kopts argument is ignored")
            yield
    finally:
        kaleido.stop_sync_server(silence_warnings=True)


def _formats(formats: Sequence[str]) -> list[str]:
    out = []
    for f in formats:
        if f not in FORMATS:
            raise ValueError(f"`format` must be one of {', '.join(FORMATS)}, got {f!r}")
        if f not in out:
            out.append(f)
    if not out:
        raise ValueError("`format` needs at least one of png, html")
    return out


def _numbers(only: Sequence[int] | None) -> list[int]:
    if only is None:
        return sorted(PAPER_FIGURES)
    out = []
    for n in only:
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or int(n) not in PAPER_FIGURES:
            raise ValueError(f"`only` must be figure numbers in 2-15 (Fig. 1 is the model sketch), got {n!r}")
        if int(n) not in out:
            out.append(int(n))
    if not out:
        raise ValueError("`only` needs at least one figure number")
    return out


def write_figures(
    out_dir: str | os.PathLike,
    formats: Sequence[str] = ("png", "html"),
    progress: bool = True,
    only: Sequence[int] | None = None,
) -> list[Path]:
    """Write the paper's figures into ``out_dir`` as ``figNN.png`` / ``figNN.html``.

    Parameters
    ----------
    out_dir : path-like
        the directory (created if missing).
    formats : sequence of {"png", "html"}
        PNG at ``PNG_SCALE`` x the layout size; HTML with plotly.js embedded (opens offline).
    progress : bool
        a tqdm bar on stderr.
    only : sequence of int, optional
        figure numbers (2-15); default all.

    Returns
    -------
    list of Path
        the files written, in figure order.
    """
    fmts = _formats(formats)
    numbers = _numbers(only)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"`out` must be a directory, got the file {str(out)!r}")
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    from tqdm import tqdm

    bar = tqdm(total=len(numbers), desc="paper figures", unit="fig", disable=not progress)
    server = _image_server() if "png" in fmts else contextlib.nullcontext()
    with bar, server:
        for n in numbers:
            spec = PAPER_FIGURES[n]
            bar.set_postfix_str(f"Fig. {n}")
            fig = spec.build()
            for f in fmts:
                path = out / f"{spec.stem}{FORMATS[f]}"
                if f == "png":  # at the width the builders lay labels out for, not plotly's 700 px
                    fig.write_image(path, width=fig.layout.width or figures.NORMAL.width, scale=PNG_SCALE)
                else:
                    fig.write_html(path, include_plotlyjs=True, full_html=True,
                                   config={"displaylogo": False})
                written.append(path)
            bar.update(1)
    return written
