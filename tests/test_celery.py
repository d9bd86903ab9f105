"""Background jobs through Celery and Redis, for real.

Starts Debian's redis-server on a free loopback port, a Celery worker
(`celery -A app:celery_app worker`) and the web app, all with
HALFCAR_REDIS_URL pointing at that Redis, then runs a design study from the
dashboard in headless Chromium: the job must run in the Celery worker (its
log says so) and its result must reach the page.
"""

import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if predicate():
                return
        except OSError:
            pass
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.fixture(scope="module")
def stack(tmp_path_factory):
    redis_server = shutil.which("redis-server")
    assert redis_server, "redis-server is required (make system-deps installs Debian's redis-server)"
    tmp = tmp_path_factory.mktemp("celery")
    redis_port, web_port = _free_port(), _free_port()
    url = f"redis://127.0.0.1:{redis_port}/0"
    env = dict(os.environ, HALFCAR_REDIS_URL=url, HALFCAR_CACHE_DIR=str(tmp / "cache"),
               HALFCAR_BIND=f"127.0.0.1:{web_port}", WEB_CONCURRENCY="1")
    procs = []
    logs = {}

    def start(name, cmd):
        logs[name] = tmp / f"{name}.log"
        procs.append(subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=open(logs[name], "w"),
                                      stderr=subprocess.STDOUT))

    start("redis", [redis_server, "--port", str(redis_port), "--bind", "127.0.0.1",
                    "--save", "", "--appendonly", "no", "--protected-mode", "yes"])
    _wait(lambda: socket.create_connection(("127.0.0.1", redis_port), timeout=1).close() or True, 20, "redis")
    start("worker", [str(BIN / "celery"), "-A", "app:celery_app", "worker", "--concurrency", "1",
                     "--loglevel", "INFO", "--without-gossip", "--without-mingle"])
    start("web", [str(BIN / "gunicorn"), "app:server"])
    base = f"http://127.0.0.1:{web_port}"
    _wait(lambda: urllib.request.urlopen(base + "/healthz", timeout=2).status == 200, 90, "the web app")
    _wait(lambda: "ready" in logs["worker"].read_text(), 90, "the Celery worker")
    yield base, logs
    for proc in reversed(procs):
        proc.terminate()
    for proc in procs:
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()


def test_study_runs_on_the_celery_worker(stack, dash_br):
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import WebDriverWait

    from halfcar.ui import ids

    base, logs = stack

    def wait(predicate, timeout=120):
        WebDriverWait(dash_br.driver, timeout, poll_frequency=0.2).until(lambda _d: predicate())

    dash_br.driver.get(base + "/")
    wait(lambda: bool(dash_br.find_elements(f"#{ids.STUDY_RUN}")))
    panel = dash_br.find_element(f"#{ids.STUDY_PANEL}")
    dash_br.driver.execute_script("arguments[0].scrollIntoView()", panel)
    dash_br.find_element(f"#{ids.STUDY_KIND} input[value='kR']").click()
    box = dash_br.find_element(f"#{ids.STUDY_KR_VALUES}")
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys(Keys.DELETE)
    box.send_keys("25000, 1000")
    dash_br.find_element(f"#{ids.STUDY_RUN}").click()
    wait(lambda: "2 of 2 sweeps" in dash_br.find_element(f"#{ids.STUDY_PROGRESS_TEXT}").text)
    wait(lambda: bool(dash_br.find_elements(f"#{ids.STUDY_FIG} .gtitle")))
    assert len(dash_br.find_elements(f"#{ids.STUDY_MESSAGE} tbody tr")) == 2
    # The job ran in the Celery worker, not in the web process.
    wait(lambda: "succeeded" in logs["worker"].read_text(), 30)
    assert dash_br.get_logs() == []
