"""Large jobs fanned out over Celery workers in chunks, so that adding workers shortens them.

Two kinds of job are grids of independent pieces:

* the (omega, y0) periodicity map (:func:`halfcar.periodicity_map`): one
  upward sweep per amplitude, a row;
* the design studies (:mod:`halfcar.studies`): one frequency sweep per
  parameter value.

:func:`periodicity_map` and :func:`parameter_study` cut the grid into chunks,
send them as a Celery ``group`` of tasks (:func:`map_rows`,
:func:`study_sweeps`), and assemble the same result objects the local
functions return, with ``progress(done, total)`` as chunks finish (returning
False revokes the rest and returns None).  Every piece goes through the
result cache -- shared in Redis when ``HALFCAR_REDIS_URL`` is set -- so a
piece any host computed before is not computed again.

Arguments and results travel as JSON (dataclasses field by field, arrays as
base64 of their bytes: exact), never as pickles.  Workers must import this
module -- the dashboard's workers, which also run its background jobs, or
compute-only workers that need nothing of the dashboard::

    HALFCAR_REDIS_URL=redis://host:6379/0 celery -A app:celery_app worker --include halfcar.fanout
    HALFCAR_REDIS_URL=redis://host:6379/0 celery -A halfcar.fanout:worker_app worker

Waiting inside a Celery task (a Dash background job on a worker) is allowed
here, but the job then holds a worker slot: give the pool at least two slots
in all.  (The dashboard's own map job does not wait: it computes the rows
itself too, :func:`halfcar.ui.compute.periodicity_map`.)
"""

from __future__ import annotations

import base64
import dataclasses
import math
import os
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from celery import Celery, group, shared_task
from celery.result import GroupResult, allow_join_result
from numpy.typing import ArrayLike

from .analysis import PeriodicityMap, SweepResult, frequency_grid, sweep
from .analysis.bifurcation import check_damped, map_row
from .analysis.linear import as_omegas
from .cache import default_cache
from .params import VehicleParams, check_int, check_real
from .solver import DEFAULT_OPTIONS, SolverOptions
from .studies import ParameterStudy, _values

__all__ = ["celery_app", "map_rows", "parameter_study", "periodicity_map", "study_sweeps"]

Progress = Callable[[int, int], Any]

#: The only classes a message may rebuild (a message names its class; anything else is refused).
_CLASSES = {cls.__name__: cls for cls in (VehicleParams, SolverOptions, SweepResult)}


def encode(value: Any) -> Any:
    """A JSON-safe, exact form of arguments and results: dataclasses, arrays, non-finite floats."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"__dc__": type(value).__name__,
                "f": {f.name: encode(getattr(value, f.name)) for f in dataclasses.fields(value)}}
    if isinstance(value, np.ndarray):
        arr = np.ascontiguousarray(value)
        return {"__nd__": [arr.dtype.str, list(arr.shape), base64.b64encode(arr.tobytes()).decode()]}
    if isinstance(value, np.generic):
        return encode(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return {"__f__": repr(value)}
    if isinstance(value, list | tuple):
        return [encode(v) for v in value]
    if isinstance(value, dict):
        return {str(k): encode(v) for k, v in value.items()}
    return value


def decode(value: Any) -> Any:
    """Inverse of :func:`encode`."""
    if isinstance(value, list):
        return [decode(v) for v in value]
    if not isinstance(value, dict):
        return value
    if "__nd__" in value:
        dtype, shape, data = value["__nd__"]
        if np.dtype(dtype).hasobject:
            raise ValueError("object arrays are not accepted")
        return np.frombuffer(base64.b64decode(data), dtype=dtype).reshape(shape).copy()
    if "__f__" in value:
        return float(value["__f__"])
    if "__dc__" in value:
        cls = _CLASSES[value["__dc__"]]
        fields = {k: decode(v) for k, v in value["f"].items()}
        for f in dataclasses.fields(cls):  # tuples travel as lists
            if isinstance(fields.get(f.name), list) and "tuple" in str(f.type):
                fields[f.name] = tuple(fields[f.name])
        return cls(**fields)
    return {k: decode(v) for k, v in value.items()}


def celery_app(url: str | None = None) -> Celery:
    """A Celery application on ``url`` (default ``$HALFCAR_REDIS_URL``) for calling the tasks."""
    url = url or os.environ.get("HALFCAR_REDIS_URL")
    if not url:
        raise RuntimeError("no broker: set HALFCAR_REDIS_URL or pass url")
    app = Celery("halfcar", broker=url, backend=url)
    app.conf.update(worker_prefetch_multiplier=1, result_expires=3600,
                    broker_connection_retry_on_startup=True, task_serializer="json",
                    result_serializer="json", accept_content=["json"])
    return app


_worker_app: Celery | None = None


def __getattr__(name: str) -> Any:
    """``worker_app``: the Celery application of ``celery -A halfcar.fanout:worker_app worker``."""
    global _worker_app
    if name == "worker_app":
        if _worker_app is None:
            _worker_app = celery_app()
        return _worker_app
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@shared_task(name="halfcar.fanout.map_rows")
def map_rows(vehicle: dict, y0s: list[float], omegas: dict, settle: int, samples: int, options: dict) -> list:
    """Rows of the periodicity map for the amplitudes ``y0s`` (each through the result cache)."""
    vehicle, omegas, options = decode(vehicle), decode(omegas), decode(options)
    cache = default_cache()
    return [encode(cache.call(map_row, vehicle, float(y0), omegas, settle, samples, options)[0])
            for y0 in y0s]


@shared_task(name="halfcar.fanout.study_sweeps")
def study_sweeps(vehicles: list, amplitudes: list, grid: dict, t_min: float, periods: float,
                 options: dict) -> list:
    """The frequency sweeps of one chunk of a design study (each through the result cache)."""
    grid, options = decode(grid), decode(options)
    cache = default_cache()
    out = []
    for vehicle, (y01, y02) in zip(decode(vehicles), amplitudes, strict=True):
        result, _ = cache.call(sweep, vehicle, y01, y02, grid, t_min=t_min, periods=periods, options=options)
        out.append(encode(result))
    return out


def _chunks(n: int, chunk: int | None) -> list[slice]:
    size = chunk if chunk is not None else max(1, math.ceil(n / 64))
    size = check_int("chunk", size, 1, 10_000)
    return [slice(i, min(i + size, n)) for i in range(0, n, size)]


def _gather(result: GroupResult, sizes: list[int], progress: Progress | None, timeout: float) -> list | None:
    """Chunk results in order, calling ``progress(done, total)`` as they finish; None if cancelled."""
    total, deadline, reported = sum(sizes), time.monotonic() + timeout, -1
    try:
        while True:
            done = sum(size for size, r in zip(sizes, result.results, strict=True) if r.ready())
            if progress is not None and done != reported:
                reported = done
                if progress(done, total) is False:
                    result.revoke()
                    return None
            if done == total:
                break
            if time.monotonic() > deadline:
                result.revoke()
                raise TimeoutError(f"fan-out job not done after {timeout:.0f} s (are workers running "
                                   "with --include halfcar.fanout?)")
            time.sleep(0.05)
        with allow_join_result():
            return result.get(timeout=timeout, disable_sync_subtasks=False)
    finally:
        result.forget()


def periodicity_map(
    vehicle: VehicleParams,
    omega: ArrayLike,
    y0: Sequence[float] | ArrayLike,
    *,
    settle: int = 100,
    samples: int = 32,
    options: SolverOptions = DEFAULT_OPTIONS,
    app: Celery | None = None,
    chunk: int | None = None,
    progress: Progress | None = None,
    timeout: float = 3600.0,
) -> PeriodicityMap | None:
    """:func:`halfcar.periodicity_map` on Celery workers, ``chunk`` amplitudes (rows) per task.

    The same validation and the same numbers as the local function; ``chunk``
    defaults to one row per task up to 64 rows (then 64 tasks).
    """
    check_damped(vehicle)
    omegas = np.sort(as_omegas(omega))
    amplitudes = np.array([check_real("y0", v) for v in np.atleast_1d(np.asarray(y0, dtype=float))])
    if not 1 <= amplitudes.size <= 1000:
        raise ValueError(f"`y0` must hold 1 to 1000 amplitudes, got {amplitudes.size}")
    settle = check_int("settle", settle, 0, 100_000)
    samples = check_int("samples", samples, 4, 4096)
    app = app or celery_app()
    start = time.perf_counter()
    parts = _chunks(amplitudes.size, chunk)
    job = group([app.signature(map_rows.name, args=(encode(vehicle), [float(v) for v in amplitudes[part]],
                                                    encode(omegas), settle, samples, encode(options)))
                 for part in parts], app=app)
    rows = _gather(job.apply_async(), [p.stop - p.start for p in parts], progress, timeout)
    if rows is None:
        return None
    rows = [decode(row) for chunk_rows in rows for row in chunk_rows]
    period, lyap, chaotic, lifts = (np.array([r[k] for r in rows]) for k in range(4))
    return PeriodicityMap(omega=omegas, y0=amplitudes, period=period, lyapunov=lyap, chaotic=chaotic,
                          lifts_off=lifts, compute_seconds=time.perf_counter() - start)


def parameter_study(
    parameter: str,
    vehicle: VehicleParams,
    values: ArrayLike,
    y0: float = 0.1,
    omega: ArrayLike | None = None,
    *,
    t_min: float = 6.0,
    periods: float = 20.0,
    options: SolverOptions = DEFAULT_OPTIONS,
    app: Celery | None = None,
    chunk: int | None = None,
    progress: Progress | None = None,
    timeout: float = 3600.0,
) -> ParameterStudy | None:
    """A design study (:mod:`halfcar.studies`) on Celery workers, ``chunk`` parameter values per task.

    ``parameter`` is ``"p"`` (:func:`~halfcar.studies.mass_centre_study`), ``"kR"``
    (:func:`~halfcar.studies.anti_roll_study`) or ``"y0"``
    (:func:`~halfcar.studies.amplitude_study`, ``y0`` unused); the result equals theirs.
    """
    if parameter == "p":
        vals = _values("p", values, (0.0, False, 1.0, False, "-"))
        vehicles = [vehicle.with_ratio(p) for p in vals]
    elif parameter == "kR":
        vals = _values("kR", values, (0.0, True, 1e8, True, "N m/rad"))
        vehicles = [dataclasses.replace(vehicle, kR=k) for k in vals]
    elif parameter == "y0":
        vals = _values("y0", values, (0.0, True, 1.0, True, "m"))
        vehicles = [vehicle] * len(vals)
    else:
        raise ValueError(f"`parameter` must be p, kR or y0, got {parameter!r}")
    if parameter == "y0":
        amplitudes = [(y, y) for y in vals]
    else:
        y0 = check_real("y0", y0)
        amplitudes = [(y0, y0)] * len(vals)
    grid = frequency_grid() if omega is None else np.asarray(omega, dtype=float)
    app = app or celery_app()
    start = time.perf_counter()
    parts = _chunks(len(vals), chunk)
    job = group([app.signature(study_sweeps.name, args=(encode(vehicles[part]), amplitudes[part],
                                                        encode(grid), float(t_min), float(periods),
                                                        encode(options)))
                 for part in parts], app=app)
    results = _gather(job.apply_async(), [p.stop - p.start for p in parts], progress, timeout)
    if results is None:
        return None
    sweeps = tuple(decode(r) for chunk_results in results for r in chunk_results)
    return ParameterStudy(parameter=parameter, values=np.asarray(vals, dtype=float), sweeps=sweeps,
                          compute_seconds=time.perf_counter() - start)
