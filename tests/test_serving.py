"""Production serving for real: gunicorn with two workers on loopback."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GUNICORN = Path(sys.executable).with_name("gunicorn")


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url, timeout=10.0):
    with urllib.request.urlopen(url, timeout=timeout) as resp:
        return resp.status, resp.read().decode()


def _wait_up(url, deadline):
    while time.monotonic() < deadline:
        try:
            return _get(url, timeout=2.0)
        except (urllib.error.URLError, ConnectionError, TimeoutError):
            time.sleep(0.1)
    raise AssertionError(f"{url} did not come up")


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    port = _free_port()
    env = dict(os.environ, HALFCAR_BIND=f"127.0.0.1:{port}", WEB_CONCURRENCY="2",
               HALFCAR_CACHE_DIR=str(tmp_path_factory.mktemp("cache")))
    env.pop("HALFCAR_REDIS_URL", None)
    # the log goes to a file: a pipe nobody reads fills up and blocks the master's next log line (the
    # replacement of a killed worker among them), and every worker and job writes to it
    log = tmp_path_factory.mktemp("log") / "gunicorn.log"
    proc = subprocess.Popen([str(GUNICORN), "app:server"], cwd=ROOT, env=env,
                            stdout=open(log, "w"), stderr=subprocess.STDOUT, text=True)
    base = f"http://127.0.0.1:{port}"
    try:
        _wait_up(base + "/healthz", time.monotonic() + 60)
        yield base, proc
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()


def _workers(master_pid):
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(master_pid)], capture_output=True, text=True)
    return [int(p) for p in out.stdout.split()]


def test_health_route(server):
    base, _ = server
    status, body = _get(base + "/healthz")
    assert status == 200
    doc = json.loads(body)
    assert doc["status"] == "ok" and "version" in doc
    assert "/" not in body.replace('"', "").split("version")[1]  # no paths leak


def test_page_served_without_debug_tools(server):
    base, _ = server
    status, html = _get(base + "/")
    assert status == 200 and "halfcar" in html
    config = json.loads(html.split('id="_dash-config" type="application/json">')[1].split("</script>")[0])
    assert config.get("ui") is False  # Dash dev-tools UI off in production
    assert "Traceback" not in html


def test_two_workers_and_a_killed_worker_is_replaced(server):
    base, proc = server
    workers = _workers(proc.pid)
    assert len(workers) == 2
    os.kill(workers[0], signal.SIGKILL)
    # the master keeps serving on the other worker and forks a replacement.  (The other worker may
    # still be loading its kernels -- it accepts only once ready -- so a loaded machine may take a while.)
    for _ in range(10):
        assert _get(base + "/healthz", timeout=60.0)[0] == 200
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and len(_workers(proc.pid)) < 2:
        time.sleep(0.2)
    assert len(_workers(proc.pid)) == 2 and workers[0] not in _workers(proc.pid)
