"""Command line: ``python -m halfcar <command> ...`` (SI units).

Commands: simulate, sweep, periodic, bifurcation, onset, speed, figures, warmup.

Every number goes through the same validated parameter classes as the
Python API.  Bad input ends with exit status 2 and one line on stderr that
names the parameter; results go to stdout as CSV (default) or JSON.
"""

from __future__ import annotations

import argparse
import dataclasses
import io
import json
import os
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import NoReturn, TextIO

import numpy as np
from tqdm import tqdm

from . import __version__
from .analysis import (
    WAVELENGTHS,
    bifurcation_diagram,
    frequency_grid,
    liftoff_onset,
    periodic_orbit,
    rest_onset,
    sweep,
    vehicle_speed,
)
from .analysis.bifurcation import check_damped
from .analysis.ride import METRICS, ride_metrics
from .drive import drive
from .params import TABLE1, TRACK_WIDTH, Road, VehicleParams, check_real
from .roads import TRACKS, RoadProfile, bump_profile, iso8608_profile, pothole_profile, profile_from_csv
from .solver import BudgetError, simulate
from .tables import parameter_header, to_csv
from .warmup import warm_up

EXIT_USAGE = 2
#: Exit status after Ctrl-C (128 + SIGINT, as a shell reports it).
EXIT_INTERRUPTED = 130

_VEHICLE_FLAGS = (
    ("m", "body mass [kg]"),
    ("Ix", "body roll inertia [kg m^2]"),
    ("m1", "left wheel mass [kg]"),
    ("m2", "right wheel mass [kg]"),
    ("k", "suspension stiffness [N/m]"),
    ("c", "suspension damping [N s/m]"),
    ("kt", "tyre stiffness [N/m]"),
    ("kR", "anti-roll stiffness [N m/rad]"),
    ("b1", "mass centre to left suspension [m]"),
    ("b2", "mass centre to right suspension [m]"),
    ("p", "mass-centre ratio b1/b [-] (with --b; instead of --b1/--b2)"),
    ("b", f"track width [m] (with --p; default {TRACK_WIDTH})"),
)

UNITS = {
    "t": "s", "x": "m", "phi": "rad", "x1": "m", "x2": "m",
    "x_dot": "m/s", "phi_dot": "rad/s", "x1_dot": "m/s", "x2_dot": "m/s",
    "xr1": "m", "xr2": "m", "I1": "-", "I2": "-",
    "omega": "rad/s", "airborne1": "-", "airborne2": "-",
    "y0_onset": "m", "first_wheel": "1 left / 2 right", "y0_rest": "m",
    "first_wheel_rest": "1 left / 2 right",
    "period": "road periods (0: none)", "stable": "1 = stable", "point": "-", "sample": "-", "direction": "-",
    "wavelength": "m", "speed_kmh": "km/h", "distance": "m", "z_left": "m", "z_right": "m",
}
for _name, _unit in (("x", "m"), ("phi", "rad"), ("x1", "m"), ("x2", "m")):
    UNITS[f"{_name}_linear"] = _unit
    UNITS[f"{_name}_separation"] = _unit
_STATE = ("x", "phi", "x1", "x2", "x_dot", "phi_dot", "x1_dot", "x2_dot")


def _columns_help(names: tuple[str, ...], notes: dict[str, str] | None = None) -> str:
    """The CSV columns of a command for its ``--help``: each name with its unit (and a note)."""
    notes = notes or {}
    return "CSV columns (after the '#' lines and a header row):\n\n" + "\n".join(
        f"  {name:<16} [{UNITS[name]}]" + (f"  {notes[name]}" if name in notes else "") for name in names)


_SWEEP_COLUMNS = ("omega", *(f"{n}_linear" for n in ("x", "phi", "x1", "x2")),
                  *(f"{n}_separation" for n in ("x", "phi", "x1", "x2")), "airborne1", "airborne2")


class InputError(Exception):
    """Bad command-line input: reported on one line, exit status 2."""


class NoResult(Exception):
    """Good input without an answer (no periodic orbit found): one line, exit status 1."""


PROG = "python -m halfcar"

#: What each column of ``simulate`` means (``simulate --help`` and the README point here).
SIMULATE_COLUMNS = (
    ("t", "s", "time, equally spaced samples on [0, --t-end]"),
    ("x", "m", "body bounce at the mass centre (up positive, from static equilibrium)"),
    ("phi", "rad", "body roll angle"),
    ("x1", "m", "left wheel hop"),
    ("x2", "m", "right wheel hop"),
    ("x_dot", "m/s", "body bounce velocity"),
    ("phi_dot", "rad/s", "roll rate"),
    ("x1_dot", "m/s", "left wheel velocity"),
    ("x2_dot", "m/s", "right wheel velocity"),
    ("xr1", "m", "road height under the left wheel"),
    ("xr2", "m", "road height under the right wheel"),
    ("I1", "-", "left lift-off indicator (eq. 11): 0 in contact, 0.05 while the left tyre is off"),
    ("I2", "-", "right lift-off indicator (eq. 12): 0 in contact, -0.05 while the right tyre is off"),
)


class _HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keeps the descriptions' line breaks; appends ``(default ...)`` where the help does not say it."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if ("default" in text or action.default in (None, False, argparse.SUPPRESS)
                or not action.option_strings):
            return text
        default = action.default
        shown = " ".join(map(str, default)) if isinstance(default, list | tuple) else "%(default)s"
        return f"{text} (default {shown})"


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _flag_names(parser: argparse.ArgumentParser) -> dict[str, str]:
    """``{dest: flag}`` for the options of ``parser``, e.g. ``t_end: --t-end``, ``road_class: --class``."""
    names = {}
    for action in parser._actions:
        longs = [o for o in action.option_strings if o.startswith("--")]
        if longs and action.dest not in ("help", "version"):
            names[action.dest] = longs[0]
    return names


#: Parameter names of the library that a command's flags set under another name, in that command's words.
_ALIASES = {
    "ride": {"depth": "`--height`", "height": "`--height`",
             "t_end": "`--length` (or a shorter profile)", "sample_rate": "the profile's sample rate"},
    "sweep": {"omega": "the grid frequency"},
    "bifurcation": {"omega": "the grid frequency"},
}


def _name_flags(message: str, flags: dict[str, str], aliases: dict[str, str] | None = None) -> str:
    """Rewrite the validators' parameter names (`t_end`) as the flags the user typed (`--t-end`).

    ``aliases`` (the command's :data:`_ALIASES`) replace a name, backticks and all, by the
    words for what the command calls it.
    """
    aliases = aliases or {}

    def name(match: re.Match) -> str:
        key = match.group(1)
        return aliases[key] if key in aliases else f"`{flags.get(key, key)}`"

    return re.sub(r"`([A-Za-z_][A-Za-z0-9_]*)`", name, message)


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def _count(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None


def _processes(text: str) -> int:
    count = _count(text)
    if count < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {count}")
    return count


def _add_vehicle(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("vehicle (defaults: Table 1 of the paper)")
    for name, help_text in _VEHICLE_FLAGS:
        if hasattr(TABLE1, name) and "default" not in help_text:
            help_text = f"{help_text} (default {getattr(TABLE1, name):g})"
        group.add_argument(f"--{name}", type=_number, metavar="X", help=help_text)


def _add_amplitudes(group: argparse._ArgumentGroup) -> None:
    g = group
    g.add_argument("--y0", type=_number, metavar="M", help="road amplitude under both wheels [m]")
    g.add_argument("--y01", type=_number, metavar="M",
                   help="left road amplitude [m] (default: the command's --y0 default)")
    g.add_argument("--y02", type=_number, metavar="M", help="right road amplitude [m] (default: --y01)")
    g.add_argument("--phase", type=_number, default=0.0, metavar="RAD",
                   help="lag of the right road behind the left [rad]: 0 in phase (the paper), pi pure roll "
                        "(default 0)")


def _add_format(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--format", choices=("csv", "json"), default="csv", help="output (default csv)")


def _vehicle(args: argparse.Namespace) -> VehicleParams:
    given = {name: getattr(args, name) for name, _ in _VEHICLE_FLAGS if getattr(args, name) is not None}
    geometry = {key: given.pop(key) for key in ("b1", "b2", "p", "b") if key in given}
    if ("p" in geometry or "b" in geometry) and ("b1" in geometry or "b2" in geometry):
        raise InputError("give the geometry as --b1/--b2 or as --p/--b, not both")
    if "b" in geometry and "p" not in geometry:
        raise InputError("`b` needs `p`: give --p with --b")
    if "p" in geometry:
        return VehicleParams.from_ratio(geometry["p"], geometry.get("b", TRACK_WIDTH), **given)
    return VehicleParams(**given, **geometry)


def _amplitudes(args: argparse.Namespace, default: float) -> tuple[float, float]:
    if args.y0 is not None and (args.y01 is not None or args.y02 is not None):
        raise InputError("give --y0, or --y01/--y02, not both")
    if args.y0 is not None:
        y0 = check_real("y0", args.y0)
        return y0, y0
    y01 = check_real("y01", args.y01 if args.y01 is not None else default)
    y02 = check_real("y02", args.y02 if args.y02 is not None else y01)
    return y01, y02


def _header(vehicle: VehicleParams | None, road: Road | RoadProfile | str | None, columns: Iterable[str],
            **extra: str) -> list[str]:
    """A CSV's ``#`` lines: what it was computed for (every parameter, with units) and each column's unit."""
    units = ", ".join(f"{name} [{UNITS.get(name, '-')}]" for name in columns)
    return parameter_header(vehicle, road, **extra, columns=units)


def _emit(columns: dict[str, np.ndarray], fmt: str, out: TextIO, extra: dict | None = None,
          header: list[str] | None = None, vehicle: VehicleParams | None = None) -> None:
    """Write ``columns`` as CSV (under ``header``, each line behind ``# ``) or as JSON (with ``extra``)."""
    names = list(columns)
    if fmt == "json":
        payload: dict = {name: np.asarray(columns[name]).tolist() for name in names}
        payload["units"] = {name: UNITS.get(name, "") for name in names}
        payload.update(extra or {})
        if vehicle is not None:
            payload["vehicle"] = dataclasses.asdict(vehicle)
        json.dump(payload, out, allow_nan=False)
        out.write("\n")
        return
    out.write(to_csv(columns, header=header or ()))


def _cmd_simulate(args: argparse.Namespace, out: TextIO) -> None:
    vehicle = _vehicle(args)
    y01, y02 = _amplitudes(args, default=0.01)
    road = Road(y01=y01, y02=y02, omega=args.omega, phase=args.phase)
    resp = simulate(vehicle, road, t_end=args.t_end, samples=args.samples, initial=args.initial)
    extra = {
        "events": [{"t": e.t, "wheel": e.wheel, "kind": e.kind} for e in resp.events],
        "n_steps": resp.n_steps,
        "road": dataclasses.asdict(road), "initial": args.initial,
    }
    columns = resp.columns()
    _emit(columns, args.format, out, extra, _header(vehicle, road, columns), vehicle)


def _cmd_sweep(args: argparse.Namespace, out: TextIO) -> None:
    vehicle = _vehicle(args)
    y01, y02 = _amplitudes(args, default=0.1)
    grid = frequency_grid(args.omega_min, args.omega_max, args.points)
    given = {name: value for name, value in (("t_min", args.t_min), ("periods", args.periods),
                                             ("initial", args.initial)) if value is not None}
    result = sweep(vehicle, y01, y02, grid, **given, response=args.response, phase=args.phase)
    extra: dict = {"compute_seconds": result.compute_seconds, "y01": y01, "y02": y02,
                   "response": args.response}
    if args.response == "steady":
        extra["steady_onset"] = result.steady_onset
        extra["bifurcations"] = [
            {"kind": b.kind, "omega": b.omega, "period": b.period, "gain": b.gain,
             "multiplier": _complex(b.multiplier), "wheel": b.wheel} for b in result.bifurcations
        ]
    else:
        extra["separation_omega"] = result.separation_omega
    columns = result.columns()
    measured = ("steady state (orbits, their least period and stability)" if args.response == "steady" else
                f"peak over the second half of a run from {result.initial} of max({result.t_min:g} s, "
                f"{result.periods:g} road periods)")
    road = (f"harmonic, y01 = {y01!r} m, y02 = {y02!r} m, phase (right behind left) = {args.phase!r} rad; "
            f"*_separation: {measured}")
    _emit(columns, args.format, out, extra, _header(vehicle, road, columns), vehicle)


def _complex(z: complex) -> list[float] | None:
    """A complex number as JSON ``[re, im]`` (None when undefined)."""
    return None if not np.isfinite(z) else [float(z.real), float(z.imag)]


def _cmd_periodic(args: argparse.Namespace, out: TextIO) -> None:
    vehicle = _vehicle(args)
    y01, y02 = _amplitudes(args, default=0.1)
    road = Road(y01=y01, y02=y02, omega=check_real("omega", args.omega), phase=args.phase)
    if args.period is None:
        check_damped(vehicle)  # the search settles first: without damping nothing settles
    elif args.period > args.max_period:
        raise InputError(f"--period {args.period} is longer than --max-period {args.max_period}")
    start = time.perf_counter()
    orbit = periodic_orbit(vehicle, road, args.period, settle=args.settle, max_period=args.max_period)
    seconds = time.perf_counter() - start
    if args.format == "csv":
        if not orbit.found:  # (JSON says so in its document; an empty table would pass for a result)
            raise NoResult(orbit.message)
        columns = {"point": np.arange(orbit.points.shape[0], dtype=np.int64),
                   **{name: orbit.points[:, i] for i, name in enumerate(_STATE)}}
        _emit(columns, "csv", out, header=[*_header(vehicle, road, columns),
                                           f"least period (road periods): {orbit.period}; {orbit.message}"])
        return
    doc = {
        "period": orbit.period,
        "state": orbit.state.tolist() if orbit.found else None,
        "multipliers": [_complex(m) for m in orbit.multipliers] if orbit.found else None,
        "stable": orbit.stable,
        "instability": orbit.instability,
        "amplitude": ({name: float(orbit.amplitude[i]) for i, name in enumerate(_STATE[:4])}
                      if orbit.found else None),
        "airborne": orbit.airborne.tolist() if orbit.found else None,
        "n_events": orbit.n_events,
        "residual": orbit.residual if orbit.found else None,
        "message": orbit.message,
        "omega": road.omega, "y01": y01, "y02": y02,
        "units": {"state": "m, rad, m, m, m/s, rad/s, m/s, m/s", "amplitude": "m, rad, m, m",
                  "residual": "m, m/s"},
        "compute_seconds": seconds,
    }
    json.dump(doc, out, allow_nan=False)
    out.write("\n")


def _cmd_bifurcation(args: argparse.Namespace, out: TextIO) -> None:
    vehicle = _vehicle(args)
    y01, y02 = _amplitudes(args, default=0.1)
    grid = frequency_grid(args.omega_min, args.omega_max, args.points)
    bar = None if args.quiet else tqdm(total=len(grid) * (2 if args.direction == "both" else 1),
                                       unit="ω", desc="bifurcation", file=sys.stderr, leave=False,
                                       delay=0.5)  # not drawn for input that is refused at once

    stop = threading.Event()

    def progress(done: int, total: int) -> bool:
        if bar is not None:
            bar.update(done - bar.n)
        return not stop.is_set()

    def interrupt(signum: int, frame: object) -> None:  # Ctrl-C: stop after the current frequencies
        stop.set()
        print(f"\n{PROG} bifurcation: stopping ...", file=sys.stderr, flush=True)

    in_main = threading.current_thread() is threading.main_thread()  # (signal handlers live there only)
    previous = signal.signal(signal.SIGINT, interrupt) if in_main else None
    try:
        diagram = bifurcation_diagram(vehicle, y01, y02, grid, settle=args.settle, samples=args.samples,
                                      phase=args.phase,
                                      direction=args.direction, progress=progress)
    finally:
        if in_main:
            signal.signal(signal.SIGINT, previous)
        if bar is not None:
            bar.close()
    if diagram is None:
        raise KeyboardInterrupt
    if args.format == "json":
        doc = {"points": diagram.points(), "compute_seconds": diagram.compute_seconds, "settle": args.settle,
               "samples": args.samples, "y01": y01, "y02": y02,
               "units": {"omega": "rad/s", "period": "road periods", "lyapunov": "1/s"}}
        json.dump(doc, out, allow_nan=False)
        out.write("\n")
        return
    cols = diagram.columns()
    cols["direction"] = np.array(diagram.directions)[cols["direction"] if len(diagram.directions) == 2
                                                   else np.zeros_like(cols["direction"])]
    road = (f"harmonic, y01 = {y01!r} m, y02 = {y02!r} m, phase (right behind left) = {args.phase!r} rad; "
            f"samples w(kT) after {args.settle} settling road periods at each omega")
    out.write(to_csv(cols, header=_header(vehicle, road, cols)))


def _profile(args: argparse.Namespace, track_width: float) -> RoadProfile:
    """The road profile the ``road``/``ride`` flags describe, its tracks ``track_width`` [m] apart."""
    kind = getattr(args, "road", "iso8608")
    if getattr(args, "file", None) is not None and kind != "file":
        raise InputError("--file is read with --road file")
    if kind == "file" and args.file is None:
        raise InputError("--road file needs --file PATH (CSV distance,z_left,z_right)")
    if args.road_class is not None and kind != "iso8608":
        raise InputError(f"--class is the ISO 8608 road's: it does not apply to --road {kind}")
    if kind == "iso8608":
        if args.road_class is None:
            raise InputError("--road iso8608 needs --class (A to H)")
        return iso8608_profile(args.road_class, args.length, args.dx, args.seed, args.tracks,
                               track_width=track_width)
    if kind in ("bump", "pothole"):
        make = bump_profile if kind == "bump" else pothole_profile
        try:
            return make(args.event_length, args.height, args.dx, args.wheels)
        except ValueError as exc:  # the event's `length` is the flag --event-length
            raise ValueError(str(exc).replace("`length`", "`event_length`")) from None
    if args.file is None:
        raise InputError("--road file needs --file PATH (CSV distance,z_left,z_right)")
    try:
        return profile_from_csv(Path(args.file))
    except OSError as exc:
        raise InputError(f"cannot read --file {args.file}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise InputError(f"--file {args.file} is not a text (UTF-8) CSV") from None
    except ValueError as exc:
        raise InputError(f"--file {args.file}: {exc}") from None


def _cmd_road(args: argparse.Namespace, out: TextIO) -> None:
    width = check_real("b", args.b)
    profile = _profile(args, width)
    columns = {"distance": profile.distance, "z_left": profile.left, "z_right": profile.right}
    out.write(to_csv(columns, header=_header(None, profile, columns, tracks=f"{width!r} m apart")))


def _cmd_ride(args: argparse.Namespace, out: TextIO) -> None:
    vehicle = _vehicle(args)
    profile = _profile(args, vehicle.b)  # the road's tracks lie one track width of the car apart
    start = time.perf_counter()
    resp = drive(vehicle, profile, args.speed)
    metrics = ride_metrics(resp, rattle_space=args.rattle_space if args.rattle_space is not None else np.inf)
    seconds = time.perf_counter() - start
    values = metrics.as_dict()
    if args.format == "json":
        doc = {**values, "compute_seconds": seconds, "duration": metrics.duration, "speed_kmh": args.speed,
               "road": profile.description, "n_events": resp.n_events,
               "units": {name: unit for name, (unit, _) in METRICS.items()}}
        json.dump(doc, out, allow_nan=False)
        out.write("\n")
        return
    names, numbers, units = [], [], []
    for name, value in values.items():
        pairs = zip(("_left", "_right"), value, strict=True) if isinstance(value, list) else [("", value)]
        for suffix, number in pairs:
            names.append(name + suffix)
            numbers.append(number)
            units.append(METRICS[name][0].replace("²", "^2"))  # (ASCII: a CSV in any locale's encoding)
    header = [*parameter_header(vehicle, profile), f"speed = {args.speed!r} [km/h]"]
    out.write(to_csv({"metric": np.array(names), "value": np.array(numbers), "unit": np.array(units)},
                     header=header))


def _cmd_onset(args: argparse.Namespace, out: TextIO) -> None:
    vehicle = _vehicle(args)
    grid = frequency_grid(args.omega_min, args.omega_max, args.points)
    steady = liftoff_onset(vehicle, grid)
    try:
        rest = rest_onset(vehicle, grid)
    except BudgetError as exc:  # (its advice names the library's run-length parameters, not flags of `onset`)
        raise InputError(f"{str(exc).split(';')[0]}; use fewer --points or a higher --omega-min") from None
    columns = {**steady.columns(), "y0_rest": rest.y0_rest, "first_wheel_rest": rest.first_wheel}
    road = ("harmonic, equal under both wheels; y0_onset: the linear steady state lifts a wheel above it; "
            "y0_rest: a run from rest lifts one above it")
    _emit(columns, args.format, out, header=_header(vehicle, road, columns), vehicle=vehicle)


def _cmd_speed(args: argparse.Namespace, out: TextIO) -> None:
    omega = check_real("omega", args.omega)
    wavelengths = args.wavelength or list(WAVELENGTHS)
    T = np.array([check_real("wavelength", w, (0.0, False, 1e4, True, "m")) for w in wavelengths])
    columns = {"wavelength": T, "speed_kmh": vehicle_speed(omega, T)}
    road = f"harmonic, omega = {omega!r} rad/s; speed_kmh = 3.6 omega T / (2 pi) (eq. 13, T in m)"
    _emit(columns, args.format, out, {"omega": omega}, header=_header(None, road, columns))


def _cmd_figures(args: argparse.Namespace, out: TextIO) -> None:
    from .reproduce import write_figures  # lazy: plotly and kaleido only for this command

    for path in write_figures(args.out, args.format, progress=not args.quiet, only=args.only):
        out.write(f"{path}\n")


def _cmd_warmup(args: argparse.Namespace, out: TextIO) -> None:
    start = time.perf_counter()
    if not args.quiet:
        print("halfcar warmup: compiling the solver kernels into numba's disk cache "
              "(about a minute on a fresh install, on two idle cores; a few seconds once cached) ...",
              file=sys.stderr, flush=True)
    done = threading.Event()

    def tick() -> None:  # a live elapsed-time line on a terminal, so a long first compile is visibly alive
        while not done.wait(1.0):
            print(f"\r  {time.perf_counter() - start:4.0f} s", end="", file=sys.stderr, flush=True)

    ticker = threading.Thread(target=tick, daemon=True) if sys.stderr.isatty() and not args.quiet else None
    if ticker is not None:
        ticker.start()
    try:
        warm_up(processes=args.processes)
    finally:
        done.set()
        if ticker is not None:
            ticker.join()
            print("\r", end="", file=sys.stderr)
    out.write(f"kernels ready in {time.perf_counter() - start:.1f} s\n")


def build_parser() -> argparse.ArgumentParser:
    """The ``python -m halfcar`` argument parser."""
    parser = _Parser(
        prog=PROG,
        description="Exact lift-off dynamics of the roll-plane half-car (SI units throughout).",
        epilog=f"`{PROG} COMMAND --help` lists the flags of a command and their defaults.",
    )
    parser.add_argument("--version", action="version", version=f"halfcar {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    sim = sub.add_parser("simulate", help="time response on a harmonic road",
                         description="Time response on the road y_1 = y01 sin(omega t), "
                                     "y_2 = y02 sin(omega t - phase), from static equilibrium at rest\n"
                                     "(or the linear steady orbit with --initial steady).\n\n"
                                     "Output: CSV -- '#' lines with every parameter and each column's "
                                     "unit, a header row, one row per sample (--format json: "
                                     "one list per column,\n"
                                     "plus units, the located lift-off/touch-down events and the step "
                                     "count). Columns:\n\n"
                                     + "\n".join(f"  {name:<8} [{unit}]{' ' * (6 - len(unit))}{text}"
                                                 for name, unit, text in SIMULATE_COLUMNS)
                                     + "\n\nDisplacements are from the static equilibrium, up positive; "
                                       "left is wheel 1, right is wheel 2.")
    _add_vehicle(sim)
    road = sim.add_argument_group("road (default y0 = 0.01 m, omega = 8 rad/s: Fig. 2)")
    _add_amplitudes(road)
    road.add_argument("--omega", type=_number, default=8.0, metavar="W", help="road frequency [rad/s]")
    sim.add_argument("--t-end", type=_number, default=5.0, metavar="S", help="duration [s] (default 5)")
    sim.add_argument("--samples", type=_count, default=2001, metavar="N",
                     help="samples, equally spaced on [0, --t-end] (default 2001)")
    sim.add_argument("--initial", choices=("rest", "steady"), default="rest",
                     help="start at rest (paper) or on the linear steady orbit")
    _add_format(sim)
    sim.set_defaults(run=_cmd_simulate)

    swp = sub.add_parser("sweep", help="frequency response with and without separation",
                         description="Peak |q| over the second half of each run, linear and with "
                                     "separation, amplitudes in m or rad; airborne fractions.\n\n"
                                     + _columns_help((*_SWEEP_COLUMNS, "period", "stable"), {
                                         "x_linear": "linear steady amplitude (both wheels on the road)",
                                         "x_separation": "with lift-off: the window's peak, or the steady "
                                                         "amplitude (--response steady)",
                                         "airborne1": "fraction of the time the left wheel is in the air",
                                         "period": "--response steady only",
                                         "stable": "--response steady only"}))
    _add_vehicle(swp)
    _add_amplitudes(swp.add_argument_group("road amplitude (default y0 = 0.1 m)"))
    _add_grid(swp)
    # (None: not given -- the window's defaults apply, and a steady response refuses them as meaningless)
    swp.add_argument("--t-min", type=_number, metavar="S", help="window: shortest run [s] (default 6)")
    swp.add_argument("--periods", type=_number, metavar="X",
                     help="window: road periods per run at least (default 20)")
    swp.add_argument("--initial", choices=("rest", "steady"),
                     help="window: start at rest (paper) or on the linear steady orbit (default rest)")
    swp.add_argument("--response", choices=("window", "steady"), default="window",
                     help="window: the paper's peak over the second half of a short run; steady: the "
                          "steady state orbit by orbit, with columns period (0 = not periodic) and stable "
                          "(default window)")
    _add_format(swp)
    swp.set_defaults(run=_cmd_sweep)

    per = sub.add_parser("periodic", help="periodic orbit by shooting, with Floquet multipliers",
                         description="Newton on the stroboscopic map with the exact monodromy. Without "
                                     "--period the motion settles and the least period 1..--max-period of a "
                                     "stable orbit is found (period null when there is none). JSON: period, "
                                     "state (at t = 0 mod nT), multipliers ([re, im]), stable, amplitude, "
                                     "residual; CSV: the orbit's Poincare points w(kT), k = 0..period-1.\n\n"
                                     + _columns_help(("point", *_STATE), {"point": "k"}))
    _add_vehicle(per)
    proad = per.add_argument_group("road (default y0 = 0.1 m)")
    _add_amplitudes(proad)
    proad.add_argument("--omega", type=_number, required=True, metavar="W", help="road frequency [rad/s]")
    per.add_argument("--period", type=_count, metavar="N",
                     help="look for an orbit of this period [road periods]; the orbit found is reported with "
                          "its least period (a divisor of N: a period-1 orbit is also one of period 17)")
    per.add_argument("--max-period", type=_count, default=16, metavar="N",
                     help="longest period searched (default 16)")
    per.add_argument("--settle", type=_count, default=200, metavar="N",
                     help="road periods settled before the search (default 200)")
    per.add_argument("--format", choices=("csv", "json"), default="json", help="output (default json)")
    per.set_defaults(run=_cmd_periodic)

    bif = sub.add_parser("bifurcation", help="stroboscopic samples against omega, swept up and down",
                         description="For each omega: settle (continuing the state from the previous "
                                     "omega), then record Poincare samples w(kT). CSV: one row per sample, "
                                     "omega,direction,sample,x,phi,x1,x2; JSON: per (omega, direction) the "
                                     "period (null: not periodic) and the Lyapunov exponent [1/s].\n\n"
                                     + _columns_help(("omega", "direction", "sample", "x", "phi", "x1", "x2"),
                                                     {"direction": "up or down", "sample": "k of w(kT)"}))
    _add_vehicle(bif)
    _add_amplitudes(bif.add_argument_group("road amplitude (default y0 = 0.1 m)"))
    _add_grid(bif)
    bif.add_argument("--settle", type=_count, default=200, metavar="N",
                     help="road periods to settle (default 200)")
    bif.add_argument("--samples", type=_count, default=64, metavar="M",
                     help="Poincare samples per omega (default 64)")
    bif.add_argument("--direction", choices=("up", "down", "both"), default="both",
                     help="sweep direction (default both)")
    bif.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    _add_format(bif)
    bif.set_defaults(run=_cmd_bifurcation)

    rd = sub.add_parser("road", help="an ISO 8608 random road profile as CSV",
                        description="A random road profile of an ISO 8608 class (Gd(n0) at n0 = 0.1 "
                                    "cycles/m, waviness 2), reproducible by seed. CSV "
                                    "distance,z_left,z_right [m].")
    _add_profile(rd, events=False)
    rd.add_argument("--b", type=_number, default=TRACK_WIDTH, metavar="M",
                    help="track width [m]: how far apart the two tracks are (their coherence)")
    rd.set_defaults(run=_cmd_road, road="iso8608")

    rde = sub.add_parser("ride", help="ride and road-holding metrics driving over a road",
                         description="Drive over a road profile at a constant speed (exact lift-off on the "
                                     "piecewise-linear road) and report the ride and road-holding metrics: "
                                     + "; ".join(f"{k} [{u}]" for k, (u, _) in METRICS.items()) + ".")
    _add_vehicle(rde)
    rde.add_argument("--road", choices=("iso8608", "bump", "pothole", "file"), default="iso8608",
                     help="the road (default iso8608)")
    rde.add_argument("--speed", type=_number, required=True, metavar="KMH", help="vehicle speed [km/h]")
    _add_profile(rde, events=True)
    rde.add_argument("--rattle-space", type=_number, metavar="M",
                     help="suspension travel limit for travel_exceeded [m] (default none)")
    _add_format(rde)
    rde.set_defaults(run=_cmd_ride)

    ons = sub.add_parser("onset", help="road amplitude at which a wheel starts to leave the road",
                         description="Two boundaries: y0_onset, the steady-state (grazing) onset "
                                     "y0*(omega) = min_i x_Ti/|H_i - 1|; y0_rest, the smallest amplitude at "
                                     "which a run from rest (the paper's window) lifts a wheel.\n\n"
                                     + _columns_help(("omega", "y0_onset", "first_wheel", "y0_rest",
                                                      "first_wheel_rest")))
    _add_vehicle(ons)
    _add_grid(ons)
    _add_format(ons)
    ons.set_defaults(run=_cmd_onset)

    spd = sub.add_parser("speed", help="vehicle speed that excites a frequency (eq. 13)",
                         description="The speed v = 3.6 T omega / (2 pi) [km/h] at which a road of "
                                     "wavelength T [m] excites omega (eq. 13).\n\n"
                                     + _columns_help(("wavelength", "speed_kmh")))
    spd.add_argument("--omega", type=_number, required=True, metavar="W", help="road frequency [rad/s]")
    spd.add_argument("--wavelength", type=_number, action="append", metavar="T",
                     help="road wavelength [m]; repeat for several (default: eq. 14)")
    _add_format(spd)
    spd.set_defaults(run=_cmd_speed)

    figs = sub.add_parser("figures", help="regenerate the paper's Figs. 2-15 as PNG and HTML",
                          description="Build the paper's Figs. 2-15 from the inputs it states, with the "
                                      "dashboard's figure builders, and write figNN.png / figNN.html "
                                      "(plotly.js embedded: opens offline). Prints the files written.")
    figs.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    figs.add_argument("--only", type=_count, nargs="+", metavar="N",
                      help="figure numbers, e.g. --only 2 9 14 (default: 2-15)")
    figs.add_argument("--format", nargs="+", choices=("png", "html"), default=["png", "html"],
                      help="png and/or html (default both)")
    figs.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    figs.set_defaults(run=_cmd_figures)

    warm = sub.add_parser("warmup", help="compile the solver kernels into numba's disk cache",
                          description="Compile (or load) every kernel once; run at build time "
                                      "so that no server worker pays the compile (NUMBA_CACHE_DIR).")
    warm.add_argument("--processes", type=_processes, default=min(2, os.cpu_count() or 1),
                      help="compile the kernel groups in this many processes at once (default: %(default)s)")
    warm.add_argument("--quiet", action="store_true", help="nothing on stderr")
    warm.set_defaults(run=_cmd_warmup)
    return parser


def _add_profile(parser: argparse.ArgumentParser, events: bool) -> None:
    g = parser.add_argument_group("road profile")
    g.add_argument("--class", dest="road_class", metavar="C", required=not events,
                   help="ISO 8608 class, A (very good) to H (very poor)")
    g.add_argument("--length", type=_number, default=1000.0, metavar="M",
                   help="profile length [m] (default 1000)")
    g.add_argument("--dx", type=_number, default=0.05, metavar="M", help="sample spacing [m] (default 0.05)")
    g.add_argument("--seed", type=_count, default=0, metavar="S", help="random seed (default 0)")
    g.add_argument("--tracks", choices=TRACKS, default="identical",
                   help="right track: identical, independent, or correlated by the isotropic model "
                        "(default identical)")
    if events:
        g.add_argument("--height", type=_number, default=0.05, metavar="M",
                       help="bump height or pothole depth [m] (default 0.05)")
        g.add_argument("--event-length", type=_number, default=0.5, metavar="M",
                       help="bump or pothole length [m] (default 0.5)")
        g.add_argument("--wheels", choices=("both", "left", "right"), default="both",
                       help="which wheels meet the bump or pothole (default both)")
        g.add_argument("--file", metavar="PATH", help="measured profile CSV distance,z_left,z_right [m]")


def _add_grid(parser: argparse.ArgumentParser) -> None:
    grid = parser.add_argument_group("frequency grid")
    grid.add_argument("--omega-min", type=_number, default=1.0, metavar="W", help="[rad/s] (default 1)")
    grid.add_argument("--omega-max", type=_number, default=100.0, metavar="W", help="[rad/s] (default 100)")
    grid.add_argument("--points", type=_count, default=400, metavar="N", help="frequencies (default 400)")


def main(argv: Sequence[str] | None = None, out: TextIO | None = None) -> int:
    """Run the command line; returns the exit status."""
    _tolerant_streams()
    parser = build_parser()
    args = parser.parse_args(_joined_negatives(sys.argv[1:] if argv is None else list(argv)))
    if args.command is None:  # bare `python -m halfcar`: the usage and the commands, exit 2
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    out = sys.stdout if out is None else out
    run: Callable[[argparse.Namespace, TextIO], None] = args.run
    try:
        run(args, out)
        out.flush()
    except (ValueError, InputError) as exc:  # validation, budgets (BudgetError is a ValueError)
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        command = parser._subparsers._group_actions[0].choices[args.command]  # type: ignore[union-attr]
        text = _name_flags(message, _flag_names(command), _ALIASES.get(args.command))
        print(f"{PROG} {args.command}: error: {text}", file=sys.stderr)
        return EXIT_USAGE
    except NoResult as exc:
        print(f"{PROG} {args.command}: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # e.g. piped into `head`
        _discard_stdout()
        return 0
    except KeyboardInterrupt:
        print(f"{PROG} {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:  # the output cannot be written: a full disk, an --out that cannot be a directory
        where = f" {exc.filename}" if exc.filename else ""
        print(f"{PROG} {args.command}: error: cannot write{where}: {exc.strerror or exc}", file=sys.stderr)
        _discard_stdout()
        return 1
    return 0


def _joined_negatives(argv: list[str]) -> list[str]:
    """``--m -1e3`` as ``--m=-1e3``: argparse reads a negative number only in plain form (``-1000``) as
    a value, and ``-1e3``, ``-inf`` or ``-nan`` as an unknown option."""
    out: list[str] = []
    for token in argv:
        after_flag = bool(out) and out[-1].startswith("--") and "=" not in out[-1]
        if after_flag and token.startswith("-") and len(token) > 1:
            try:
                float(token)
            except ValueError:
                pass
            else:
                out[-1] = f"{out[-1]}={token}"
                continue
        out.append(token)
    return out


def _tolerant_streams() -> None:
    """Help and messages on a terminal that cannot show every character (e.g. ASCII): replace, never fail."""
    for stream in (sys.stdout, sys.stderr):
        if isinstance(stream, io.TextIOWrapper):
            stream.reconfigure(errors="replace")


def _discard_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's last flush does not fail once more."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


if __name__ == "__main__":
    sys.exit(main())
