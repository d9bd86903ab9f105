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
    """The master's live children (a killed worker stays listed, as a zombie, until the master reaps it)."""
    ps = ["ps", "-o", "pid=,stat=", "--ppid", str(master_pid)]
    out = subprocess.run(ps, capture_output=True, text=True)
    return [int(pid) for pid, stat in (line.split() for line in out.stdout.splitlines()) if "Z" not in stat]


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


def _answered_and_held_open(base):
    """A request whose client reads the whole answer but does not close its end: the socket."""
    host, port = base.removeprefix("http://").split(":")
    sock = socket.create_connection((host, int(port)), timeout=30)
    sock.sendall(b"GET /healthz HTTP/1.1\r\nHost: localhost\r\n\r\n")
    got = b""
    while chunk := sock.recv(4096):  # the server half-closes after its answer
        got += chunk
    assert got.startswith(b"HTTP/1.1 200")
    return sock


def test_a_client_slow_to_close_does_not_hold_a_worker(server):
    """Every worker answered a client that keeps its end open; the next request is still answered at once.

    gunicorn's own close lingers up to 2 s for such a client, the sync worker serving nobody meanwhile.
    """
    base, _ = server
    held = [_answered_and_held_open(base) for _ in range(2)]  # one per worker (or both on the one that is up)
    try:
        start = time.monotonic()
        assert _get(base + "/healthz")[0] == 200
        assert time.monotonic() - start < 1.0
    finally:
        for sock in held:
            sock.close()


def test_two_workers_and_a_killed_worker_is_replaced(server):
    base, proc = server
    deadline = time.monotonic() + 60  # the master forks its workers one after the other
    while len(workers := _workers(proc.pid)) < 2 and time.monotonic() < deadline:
        time.sleep(0.2)
    assert len(workers) == 2
    os.kill(workers[0], signal.SIGKILL)
    # the master keeps serving on the other worker and forks a replacement.  (The other worker may
    # still be loading its kernels -- it accepts only once ready -- so a loaded machine may take a while.)
    for _ in range(10):
        assert _get(base + "/healthz", timeout=60.0)[0] == 200
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and (len(now := _workers(proc.pid)) < 2 or workers[0] in now):
        time.sleep(0.2)
    assert len(_workers(proc.pid)) == 2 and workers[0] not in _workers(proc.pid)


def test_a_replaced_worker_leaves_its_jobs_running_and_they_end_with_the_server(tmp_path):
    """A worker replaced after max_requests goes at once; its job still delivers; a stop ends the job."""
    import psutil
    from slotholders import holding_slots, job_pid

    from halfcar.ui import ids
    from halfcar.ui.protocol import DashSession, http_transport

    port = _free_port()
    env = dict(os.environ, HALFCAR_BIND=f"127.0.0.1:{port}", WEB_CONCURRENCY="2",
               HALFCAR_CACHE_DIR=str(tmp_path / "cache"), HALFCAR_JOBS_DIR=str(tmp_path / "jobs"),
               HALFCAR_JOB_SLOTS="1")
    env.pop("HALFCAR_REDIS_URL", None)
    log = tmp_path / "gunicorn.log"
    args = [str(GUNICORN), "app:server", "--max-requests", "60", "--max-requests-jitter", "0"]
    proc = subprocess.Popen(args, cwd=ROOT, env=env, stdout=open(log, "w"), stderr=subprocess.STDOUT)
    base = f"http://127.0.0.1:{port}"
    slots = tmp_path / "jobs" / "slots"
    try:
        _wait_up(base + "/healthz", time.monotonic() + 90)
        page = DashSession(http_transport(base, timeout=60.0))
        page.load()
        page.props[(ids.VISIBLE, "data")] = {"visible": ["freq"], "stale": []}
        with holding_slots(slots, 1):  # the server's one job slot is taken: its jobs wait, asleep
            page.set(ids.Y0, "value", 0.0655)
            job = page.jobs["freq-filled.data"]
            job_proc = psutil.Process(job_pid(job))
            original = set(_workers(proc.pid))
            launcher = psutil.Process(job_proc.ppid())  # forked by its worker's launcher, not the worker
            assert launcher.ppid() in original and launcher.pid not in original
            deadline = time.monotonic() + 60
            while original & set(_workers(proc.pid)) and time.monotonic() < deadline:
                _get(base + "/healthz", timeout=30.0)  # requests until both workers are replaced
            assert not original & set(_workers(proc.pid)), log.read_text()[-3000:]  # none waited for the job
            assert job_proc.is_running() and job.done is None
            assert psutil.wait_procs([launcher], timeout=30)[0]  # gone with its worker; the job runs on
        # a slot: the job computes, and its result reaches the page through the new workers
        assert page.wait(timeout=120)
        assert "0.0655" in str(page.props[(ids.STORE_SWEEP, "data")])
        assert "background job(s) left to finish on their own" in log.read_text()

        with holding_slots(slots, 1):  # again, and this time the server stops while the job waits
            page.set(ids.Y0, "value", 0.0644)
            job_proc = psutil.Process(job_pid(page.jobs["freq-filled.data"]))
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=30)
            gone, _ = psutil.wait_procs([job_proc], timeout=15)
            assert gone  # it ended with its server
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
