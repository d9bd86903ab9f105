"""Forged and unknown requests at every Dash route: a 4xx, never a 500, nothing at ERROR in the log.

The values inside a well-formed request are the callbacks' business
(tests/test_hostile.py); here the *shape* is forged: unknown and clientside
callback outputs, bodies that are not JSON objects, inputs/state/outputs that
do not fit the callback, wrong types everywhere.  Posted at the raw endpoint
through the Flask test client, and a sample of them through a live gunicorn
whose log is then read.
"""

import copy
import json
import logging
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

from halfcar.ui.protocol import DashSession, _split_outputs, flask_transport

ROOT = Path(__file__).resolve().parents[1]
UPDATE = "/_dash-update-component"
JUNK = [None, 5, -1.5, "x", "", True, [], {}, [None], [1, 2, 3], {"id": 5}, {"id": "m"}, "nope.value"]


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    os.environ.setdefault("HALFCAR_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    import app

    return app.server.test_client()


@pytest.fixture(scope="module")
def valid_bodies(client):
    """One body per server-side callback, exactly as the renderer would post it after a page load."""
    session = DashSession(flask_transport(client))
    session.load()
    bodies = []
    for dep in session.deps:
        if dep.get("clientside_function"):
            continue
        sent = []
        session.send = lambda method, path, body, _s=sent, _c=client: (_s.append(body), (204, None))[1]
        session.post(dep, changed=[])
        bodies.append(sent[0])
    return bodies


def post(client, body, raw=None, content_type="application/json", headers=None):
    data = raw if raw is not None else json.dumps(body)
    return client.post(UPDATE, data=data, content_type=content_type, headers=headers or {})


def mutations(body):
    """Structurally forged variants of one valid body."""
    for key in list(body):
        b = copy.deepcopy(body)
        del b[key]
        yield f"without {key}", b
        for junk in JUNK:
            b = copy.deepcopy(body)
            b[key] = junk
            yield f"{key}={junk!r}", b
    for slot in ("inputs", "state", "outputs"):
        items = body.get(slot)
        if not isinstance(items, list):
            continue
        for i in range(len(items)):
            for junk in JUNK:
                b = copy.deepcopy(body)
                b[slot][i] = junk
                yield f"{slot}[{i}]={junk!r}", b
        for n in (0, len(items) + 1, 200):
            b = copy.deepcopy(body)
            b[slot] = (items * 200)[:n] if items else [{"id": "m", "property": "value", "value": 1}] * n
            yield f"{slot} of length {n}", b
    for i, item in enumerate(body.get("inputs", [])):  # a pattern list of the wrong length
        if isinstance(item, list):
            for n in (0, 1, 50):
                b = copy.deepcopy(body)
                b["inputs"][i] = [{"id": {"type": "preset", "index": k}, "property": "n_clicks", "value": 1}
                                  for k in range(n)]
                yield f"inputs[{i}] pattern of {n}", b


@pytest.fixture
def errors(caplog):
    caplog.set_level(logging.WARNING)
    yield lambda: [r for r in caplog.records if r.levelno >= logging.ERROR]


def test_valid_bodies_are_still_served(client, valid_bodies):
    for body in valid_bodies:
        assert post(client, body).status_code in (200, 204), body["output"]


def test_every_callback_survives_a_forged_shape(client, valid_bodies, errors):
    failures, count = [], 0
    for body in valid_bodies:
        for name, forged in mutations(body):
            count += 1
            resp = post(client, forged)
            text = resp.get_data(as_text=True)
            if resp.status_code >= 500 or "Traceback" in text or "/work/" in text:
                failures.append((body["output"][:60], name, resp.status_code, text[:120]))
    assert count > 1000
    assert not failures, (len(failures), failures[:8])
    assert errors() == []


def test_unknown_and_clientside_callbacks_are_404(client, valid_bodies, errors):
    clientside = "y0-value.children"  # a clientside callback: there is nothing to run on the server
    for output in (clientside, "nope.children", "..a.b...c.d..", "{\"type\":\"x\"}.y", "", "." * 5000):
        resp = post(client, {"output": output, "outputs": {"id": "a", "property": "b"}, "inputs": [],
                             "changedPropIds": []})
        assert resp.status_code == 404, (output, resp.status_code)
        assert resp.get_json() == {"error": "no server-side callback has that output"}
    assert errors() == []


@pytest.mark.parametrize(("raw", "content_type", "headers", "status"), [
    ("{not json", "application/json", None, 400),
    ("", "application/json", None, 400),
    (b"\xff\xfe\x00", "application/json", None, 400),
    ("[" * 100_000 + "]" * 100_000, "application/json", None, 400),  # deep nesting
    ('{"output": 1}', "text/plain", None, 415),
    ("not gzip", "application/json", {"Content-Encoding": "gzip"}, 400),
    ("x" * (5 * 2**20), "application/json", None, 413),
    ('{"streamDownlink": {"x": 1}}', "application/json", None, 400),
    ('{"streamCancel": "abc"}', "application/json", None, 400),
])
def test_malformed_bodies(client, raw, content_type, headers, status, errors):
    resp = post(client, None, raw=raw, content_type=content_type, headers=headers)
    assert resp.status_code == status
    assert "error" in resp.get_json()
    assert errors() == []


def test_other_dash_routes(client, errors):
    for path in ("/_dash-component-suites/nope/x.js", "/_dash-component-suites/dash/../../etc/passwd",
                 "/_dash-component-suites/dash/dcc/nope.js", "/_dash-component-suites/dash/%00.js",
                 "/assets/nope.css"):
        assert client.get(path).status_code == 404, path
    for method, path in (("POST", "/_dash-layout"), ("POST", "/_dash-dependencies"), ("PUT", UPDATE),
                         ("DELETE", UPDATE), ("POST", "/healthz")):
        assert client.open(path, method=method).status_code == 405, (method, path)
    assert client.get("/_dash-layout").status_code == 200
    assert errors() == []


def test_split_outputs_helper_sanity():
    assert _split_outputs("..a.b...c.d..") == [("a", "b"), ("c", "d")]


# --- a live server: the status codes over HTTP, and the log has no ERROR and no traceback ---------------

def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _post(base, raw, content_type="application/json"):
    req = urllib.request.Request(base + UPDATE, data=raw.encode() if isinstance(raw, str) else raw,
                                 method="POST", headers={"Content-Type": content_type})
    try:
        with urllib.request.urlopen(req, timeout=30) as resp:
            return resp.status
    except urllib.error.HTTPError as err:
        return err.code


def test_live_server_answers_4xx_and_logs_no_error(tmp_path, valid_bodies):
    port = _free_port()
    log = tmp_path / "server.log"
    env = dict(os.environ, HALFCAR_BIND=f"127.0.0.1:{port}", WEB_CONCURRENCY="1",
               HALFCAR_CACHE_DIR=str(tmp_path / "cache"))
    env.pop("HALFCAR_REDIS_URL", None)
    with open(log, "w") as out:
        proc = subprocess.Popen([str(Path(sys.executable).with_name("gunicorn")), "app:server"], cwd=ROOT,
                                env=env, stdout=out, stderr=subprocess.STDOUT)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 90
        while True:
            try:
                urllib.request.urlopen(base + "/healthz", timeout=2).close()
                break
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                assert time.monotonic() < deadline, log.read_text()[-2000:]
                time.sleep(0.2)
        statuses = [
            _post(base, json.dumps({"output": "y0-value.children", "outputs": {"id": "y0-value",
                                    "property": "children"}, "inputs": [], "changedPropIds": []})),
            _post(base, "{not json"),
            _post(base, "[]"),
            _post(base, '{"output": "x"}', "text/plain"),
        ]
        for body in valid_bodies[:6]:
            forged = copy.deepcopy(body)
            forged["inputs"] = 5
            statuses.append(_post(base, json.dumps(forged)))
            forged = copy.deepcopy(body)
            forged["inputs"] = forged["inputs"][:-1]
            statuses.append(_post(base, json.dumps(forged)))
        assert statuses[:4] == [404, 400, 400, 415]
        assert all(s == 400 for s in statuses[4:]), statuses
        with urllib.request.urlopen(base + "/_dash-component-suites/nope/x.js", timeout=10) as _resp:
            pytest.fail("an unknown component file was served")
    except urllib.error.HTTPError as err:
        assert err.code == 404
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
    text = log.read_text()
    assert "Traceback" not in text and "[ERROR]" not in text and "ERROR in app" not in text, text[-3000:]
    assert '"POST /_dash-update-component HTTP/1.1" 404' in text  # the access log has the rejections
