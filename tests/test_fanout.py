"""Large jobs on Celery workers in chunks, for real: redis-server and a Celery worker process.

The fanned-out periodicity map and design study must equal the local
functions' results exactly (same numbers, same objects), report progress as
chunks finish, and be cancellable.
"""

import json
import os
import shutil
import socket
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from halfcar import TABLE1, SolverOptions, VehicleParams, fanout, periodicity_map
from halfcar.studies import anti_roll_study, mass_centre_study

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_codec_is_exact():
    sw = anti_roll_study(TABLE1, [1000.0], omega=np.linspace(5, 50, 7)).sweeps[0]
    message = {"sweep": sw, "vehicle": TABLE1, "options": SolverOptions(), "nan": float("nan"), "t": (1, 2)}
    back = fanout.decode(json.loads(json.dumps(fanout.encode(message), allow_nan=False)))
    assert back["vehicle"] == TABLE1 and back["options"] == SolverOptions()
    assert np.isnan(back["nan"]) and back["t"] == [1, 2]
    for name in ("omega", "linear", "separation", "airborne", "n_events", "n_steps", "t_end"):
        a, b = getattr(sw, name), getattr(back["sweep"], name)
        assert a.dtype == b.dtype and np.array_equal(a, b)
    with pytest.raises(KeyError):
        fanout.decode({"__dc__": "Popen", "f": {}})  # only the known result classes are rebuilt
    with pytest.raises(ValueError):
        fanout.decode({"__nd__": ["|O", [1], ""]})


def _wait_port(port, timeout=20):
    deadline = time.monotonic() + timeout
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return
        except OSError:
            assert time.monotonic() < deadline, "redis did not start"
            time.sleep(0.1)


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    redis_server = shutil.which("redis-server")
    assert redis_server, "redis-server is required (make system-deps installs Debian's redis-server)"
    tmp = tmp_path_factory.mktemp("fanout")
    port = _free_port()
    url = f"redis://127.0.0.1:{port}/0"
    redis_proc = subprocess.Popen([redis_server, "--port", str(port), "--bind", "127.0.0.1", "--save", "",
                                   "--appendonly", "no"], stdout=subprocess.DEVNULL)
    _wait_port(port)
    log = tmp / "worker.log"
    env = dict(os.environ, HALFCAR_REDIS_URL=url, HALFCAR_CACHE_DIR=str(tmp / "cache"))
    worker = subprocess.Popen([str(BIN / "celery"), "-A", "halfcar.fanout:worker_app", "worker",
                               "--concurrency", "2", "--loglevel", "INFO", "--without-gossip",
                               "--without-mingle"],
                              cwd=tmp, env=env, stdout=open(log, "w"), stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 90
    while "ready" not in log.read_text():
        assert time.monotonic() < deadline and worker.poll() is None, log.read_text()[-2000:]
        time.sleep(0.2)
    assert "halfcar.fanout.map_rows" in log.read_text()  # the worker registered the tasks
    celery = fanout.celery_app(url)
    celery.halfcar_log = log
    yield celery
    worker.terminate()
    try:
        worker.wait(timeout=30)
    except subprocess.TimeoutExpired:
        worker.kill()
    redis_proc.terminate()
    redis_proc.wait(timeout=20)


def test_periodicity_map_equals_the_local_one(app):
    omega, y0 = np.linspace(20.0, 80.0, 9), [0.03, 0.06, 0.09, 0.12, 0.15]
    calls = []
    remote = fanout.periodicity_map(TABLE1, omega, y0, settle=40, samples=16, app=app, chunk=2,
                                    progress=lambda done, total: calls.append((done, total)))
    local = periodicity_map(TABLE1, omega, y0, settle=40, samples=16)
    for name in ("omega", "y0", "period", "chaotic", "lifts_off"):
        assert np.array_equal(getattr(remote, name), getattr(local, name)), name
    assert np.array_equal(remote.lyapunov, local.lyapunov, equal_nan=True)
    assert calls[0][1] == 5 and calls[-1] == (5, 5) and [d for d, _ in calls] == sorted(d for d, _ in calls)


def test_design_study_equals_the_local_one(app):
    omega = np.linspace(5.0, 60.0, 12)
    vehicle = replace(TABLE1, k=12000.0)
    remote = fanout.parameter_study("p", vehicle, [0.35, 0.4, 0.45], omega=omega, app=app)
    local = mass_centre_study(vehicle, [0.35, 0.4, 0.45], omega=omega)
    assert remote.parameter == "p" and np.array_equal(remote.values, local.values)
    for a, b in zip(remote.sweeps, local.sweeps, strict=True):
        assert np.array_equal(a.separation, b.separation) and np.array_equal(a.linear, b.linear)
        assert a.separation_omega == b.separation_omega
    assert np.array_equal(remote.relative_difference(), local.relative_difference())
    with pytest.raises(ValueError, match="`kR`"):
        fanout.parameter_study("kR", TABLE1, [-5.0], app=app)


def test_cancel_returns_none(app):
    assert fanout.periodicity_map(TABLE1, np.linspace(20, 80, 30), np.linspace(0.01, 0.2, 12), settle=200,
                                  app=app, progress=lambda done, total: False) is None


def _dashboard_map(monkeypatch, cache, fan_out):
    from halfcar.ui import compute

    monkeypatch.setitem(compute.PMAP_SIZES, "coarse", (9, 6))
    monkeypatch.setattr(compute, "PMAP_SETTLE", 40)
    monkeypatch.setattr(compute, "PMAP_SAMPLES", 16)
    calls = []
    got = compute.periodicity_map(TABLE1, "coarse", progress=lambda done, total: calls.append(done) or True,
                                  cache=cache, fan_out=fan_out)
    omega, y0 = compute.pmap_grid("coarse")
    local = periodicity_map(TABLE1, omega, y0, settle=40, samples=16)
    for name in ("omega", "y0", "period", "chaotic", "lifts_off"):
        assert np.array_equal(getattr(got.result, name), getattr(local, name)), name
    assert np.array_equal(got.result.lyapunov, local.lyapunov, equal_nan=True)
    assert calls == list(range(1, 7))


def test_the_dashboard_map_fans_out_its_rows(app, tmp_path, monkeypatch):
    """The dashboard's map job sends its rows to the workers and works through them itself from the end."""
    from halfcar.cache import ResultCache

    before = app.halfcar_log.read_text().count("map_rows[")
    _dashboard_map(monkeypatch, ResultCache(tmp_path, redis_url=app.conf.broker_url), app)
    assert app.halfcar_log.read_text().count("map_rows[") > before  # the worker took some of the rows


def test_the_dashboard_map_finishes_with_no_worker_free(app, tmp_path, monkeypatch):
    """Tasks nobody runs (here: a broker database no worker listens on) must not stall the job."""
    from halfcar.cache import ResultCache

    idle = fanout.celery_app(app.conf.broker_url.rsplit("/", 1)[0] + "/7")
    _dashboard_map(monkeypatch, ResultCache(tmp_path, redis_url=app.conf.broker_url), idle)


def test_the_fanned_out_map_refuses_an_undamped_car_as_the_local_one_does():
    """Before any task is sent (no broker needed): there is no attractor to classify without damping."""
    with pytest.raises(ValueError, match=r"without damping \(`c` = 0\)"):
        fanout.periodicity_map(VehicleParams(c=0.0), np.linspace(5, 20, 4), [0.05])
