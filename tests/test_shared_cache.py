"""The result cache shared in Redis, for real: Debian's redis-server on a free loopback port.

Unit level: the same keys as on disk, hits across cache objects (processes),
``lookup`` never computes, the size bound evicts the least recently used
entries, a Redis that is down degrades to computing.  Serving level: two
gunicorn instances on different ports with ``HALFCAR_REDIS_URL`` -- what one
computed is a cache hit through the other (no write to Redis, the same answer).
"""

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from halfcar import TABLE1, Road, simulate
from halfcar.cache import ResultCache, cache_directory
from halfcar.ui.protocol import DashSession, http_transport

ROOT = Path(__file__).resolve().parents[1]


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
        except (OSError, urllib.error.URLError):
            pass
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.fixture(scope="module")
def redis_url(tmp_path_factory):
    server = shutil.which("redis-server")
    assert server, "redis-server is required (make system-deps installs Debian's redis-server)"
    port = _free_port()
    proc = subprocess.Popen([server, "--port", str(port), "--bind", "127.0.0.1", "--save", "",
                             "--appendonly", "no"], stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    _wait(lambda: socket.create_connection(("127.0.0.1", port), timeout=1).close() or True, 20, "redis")
    yield f"redis://127.0.0.1:{port}/0"
    proc.terminate()
    proc.wait(timeout=20)


@pytest.fixture
def client(redis_url):
    import redis

    c = redis.Redis.from_url(redis_url)
    c.flushdb()
    return c


def _writes(client):
    return client.info("commandstats").get("cmdstat_evalsha", {}).get("calls", 0)


def test_hit_through_another_cache_object(redis_url, client, tmp_path):
    road = Road.equal(0.1, 20.0)
    first, hit1 = ResultCache(tmp_path / "a", redis_url=redis_url).call(simulate, TABLE1, road, 1.0, 101)
    second, hit2 = ResultCache(tmp_path / "b", redis_url=redis_url).call(simulate, TABLE1, road, 1.0, 101)
    assert (hit1, hit2) == (False, True)
    assert (first.q == second.q).all() and first.events == second.events
    disk = ResultCache(tmp_path / "disk")
    key = disk.key(simulate, (TABLE1, road, 1.0, 101), {})
    assert client.exists("halfcar:cache:" + key)  # the same key as on disk: same fingerprint, same inputs


def test_lookup_never_computes(redis_url, client, tmp_path):
    cache = ResultCache(tmp_path, redis_url=redis_url)
    road = Road.equal(0.01, 8.0)
    assert cache.lookup(simulate, TABLE1, road, 1.0, 11) == (None, False)
    assert client.dbsize() == 0
    result, _ = cache.call(simulate, TABLE1, road, 1.0, 11)
    found, hit = cache.lookup(simulate, TABLE1, road, 1.0, 11)
    assert hit and (found.q == result.q).all()


def test_size_bound_evicts_least_recently_used(redis_url, client, tmp_path):
    cache = ResultCache(tmp_path, size_limit=1_000_000, redis_url=redis_url)
    roads = [Road.equal(0.01, 5.0 + i) for i in range(30)]
    cache.call(simulate, TABLE1, roads[0], 1.0, 2001)  # ~200 kB each
    for road in roads[1:]:
        cache.call(simulate, TABLE1, roads[0], 1.0, 2001)  # keep the first one in use
        cache.call(simulate, TABLE1, road, 1.0, 2001)
    store = cache._redis
    assert 0 < store.volume() <= 1_000_000 and 3 <= len(store) <= 6
    assert cache.lookup(simulate, TABLE1, roads[0], 1.0, 2001)[1]  # recently used: kept
    assert not cache.lookup(simulate, TABLE1, roads[1], 1.0, 2001)[1]  # oldest: evicted
    assert cache.lookup(simulate, TABLE1, roads[-1], 1.0, 2001)[1]
    cache.clear()
    assert client.dbsize() == 0


def test_a_redis_that_is_down_degrades_to_computing(tmp_path, caplog):
    dead = f"redis://127.0.0.1:{_free_port()}/0"
    cache = ResultCache(tmp_path, redis_url=dead)
    road = Road.equal(0.01, 8.0)
    start = time.perf_counter()
    for _ in range(5):
        result, hit = cache.call(simulate, TABLE1, road, 1.0, 11)
        assert not hit and result.q.shape == (11, 4)
    assert cache.lookup(simulate, TABLE1, road, 1.0, 11) == (None, False)
    assert time.perf_counter() - start < 5  # one failed connection, then no retry for a while
    assert sum("computing without it" in r.getMessage() for r in caplog.records) == 1


def test_the_default_location_follows_the_environment(monkeypatch, redis_url, tmp_path):
    monkeypatch.setenv("HALFCAR_CACHE_DIR", str(tmp_path / "default"))
    monkeypatch.setenv("HALFCAR_REDIS_URL", redis_url)
    assert ResultCache().shared and ResultCache(cache_directory()).shared  # how a worker makes its own
    assert not ResultCache(tmp_path / "elsewhere").shared  # an explicit other directory stays on disk
    monkeypatch.delenv("HALFCAR_REDIS_URL")
    assert not ResultCache().shared


# --- two app hosts, one Redis --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def two_hosts(redis_url, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("hosts")
    procs, bases = [], []
    for name in ("a", "b"):
        port = _free_port()
        env = dict(os.environ, HALFCAR_REDIS_URL=redis_url, HALFCAR_BIND=f"127.0.0.1:{port}",
                   WEB_CONCURRENCY="1", HALFCAR_CACHE_DIR=str(tmp / f"cache-{name}"))
        procs.append(subprocess.Popen([str(Path(sys.executable).with_name("gunicorn")), "app:server"],
                                      cwd=ROOT, env=env, stdout=open(tmp / f"{name}.log", "w"),
                                      stderr=subprocess.STDOUT))
        bases.append(f"http://127.0.0.1:{port}")
    # the dashboard's background jobs (the frequency view's fill among them) go to a Celery worker
    log = tmp / "worker.log"
    env = dict(os.environ, HALFCAR_REDIS_URL=redis_url, HALFCAR_CACHE_DIR=str(tmp / "cache-worker"))
    procs.append(subprocess.Popen([str(Path(sys.executable).with_name("celery")), "-A", "app:celery_app",
                                   "worker", "--concurrency", "1", "--loglevel", "INFO", "--without-gossip",
                                   "--without-mingle"],
                                  cwd=ROOT, env=env, stdout=open(log, "w"), stderr=subprocess.STDOUT))
    for base in bases:
        _wait(lambda b=base: urllib.request.urlopen(b + "/healthz", timeout=2).status == 200, 90, base)
    _wait(lambda: "ready" in log.read_text(), 90, "the Celery worker")
    yield bases
    for proc in procs:
        proc.send_signal(signal.SIGTERM)
    for proc in procs:
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()


def test_computed_through_one_host_is_a_hit_through_the_other(two_hosts, client):
    a, b = (DashSession(http_transport(base)) for base in two_hosts)
    a.load()
    assert a.wait(timeout=120)  # the first page's fill, if the worker had not done it yet
    entries, writes = client.zcard("halfcar:cache:@lru"), _writes(client)
    assert entries > 0  # host A computed the first view and stored it
    b.load()
    assert not b.jobs  # all in the cache: nothing to fill
    assert client.zcard("halfcar:cache:@lru") == entries and _writes(client) == writes  # B only read
    n = len(a.calls)
    a.set("y0", "value", 0.0734)  # a value nobody has asked for
    assert a.wait(timeout=120)  # the fill's job, in the Celery worker
    first = a.calls[n:]
    assert all(r.status in (200, 204) for r in first), [(r.status, str(r.body)[:200]) for r in first]
    entries, writes = client.zcard("halfcar:cache:@lru"), _writes(client)
    second = b.set("y0", "value", 0.0734)
    assert not b.jobs
    assert all(r.status in (200, 204) for r in second)
    assert client.zcard("halfcar:cache:@lru") == entries and _writes(client) == writes
    # the same figures from the cache: what each page ends up showing.  Host A answered the frequency
    # view quick and filled its steady state in a background job (views/freq.py) that a Celery worker
    # ran; host B had it all in the cache, so its first answer is the full figure, the one A's fill painted.
    assert _filled(first) and not _filled(second)
    assert _shown(first) == _shown(second) and "fig-time" in _shown(first) and "fig-freq" in _shown(first)


def _filled(results) -> list:
    return [r for r in results if r.status == 200 and r.body.get("response", {}).get("freq-filled")]


def _shown(results) -> dict:
    """The figures a page shows after these answers: each view's last, the frequency view's fill over
    its quick answer (as assets/freqfill.js paints it: the fills here are for the figure on screen)."""
    out = {}
    for r in results:
        if r.status != 200 or "response" not in r.body:  # a job started, or still running
            continue
        response = r.body["response"]
        out.update({k: v["figure"] for k, v in response.items() if k.startswith("fig-")})
        if filled := response.get("freq-filled", {}).get("data"):
            assert filled["token"] == out["fig-freq"]["layout"]["meta"]["token"]
            out["fig-freq"] = filled["figure"]
    return out
