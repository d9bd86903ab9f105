"""The on-disk cache: real diskcache in a temporary directory."""

import shutil

import pytest

from halfcar import TABLE1, Road, VehicleParams, simulate
from halfcar.cache import ResultCache, cache_directory


@pytest.fixture
def cache(tmp_path):
    return ResultCache(tmp_path / "cache")


def test_hit_after_miss_returns_equal_result(cache):
    road = Road.equal(0.1, 20.0)
    first, hit1 = cache.call(simulate, TABLE1, road, 2.0, 101)
    second, hit2 = cache.call(simulate, TABLE1, road, 2.0, 101)
    assert (hit1, hit2) == (False, True)
    assert (first.q == second.q).all() and first.events == second.events


def test_every_input_changes_the_key(cache):
    base = cache.key(simulate, (TABLE1, Road.equal(0.1, 20.0), 2.0, 101), {})
    variants = [
        ((VehicleParams(m=420.0000001), Road.equal(0.1, 20.0), 2.0, 101), {}),
        ((TABLE1, Road(0.1, 0.1000001, 20.0), 2.0, 101), {}),
        ((TABLE1, Road.equal(0.1, 20.0), 2.0000001, 101), {}),
        ((TABLE1, Road.equal(0.1, 20.0), 2.0, 102), {}),
        ((TABLE1, Road.equal(0.1, 20.0), 2.0, 101), {"initial": "steady"}),
    ]
    keys = {cache.key(simulate, args, kwargs) for args, kwargs in variants}
    assert base not in keys and len(keys) == len(variants)


def test_survives_a_new_process_object(tmp_path):
    road = Road.equal(0.01, 8.0)
    ResultCache(tmp_path / "c").call(simulate, TABLE1, road, 1.0, 11)
    _, hit = ResultCache(tmp_path / "c").call(simulate, TABLE1, road, 1.0, 11)
    assert hit


def test_deleted_directory_is_rebuilt(cache):
    road = Road.equal(0.01, 8.0)
    cache.call(simulate, TABLE1, road, 1.0, 11)
    shutil.rmtree(cache.directory)
    result, hit = cache.call(simulate, TABLE1, road, 1.0, 11)
    assert not hit and result.q.shape == (11, 4)
    _, hit = cache.call(simulate, TABLE1, road, 1.0, 11)
    assert hit


def test_corrupt_database_is_rebuilt(tmp_path):
    directory = tmp_path / "bad"
    directory.mkdir()
    (directory / "cache.db").write_bytes(b"this is not a sqlite database" * 100)
    cache = ResultCache(directory)
    result, hit = cache.call(simulate, TABLE1, Road.equal(0.01, 8.0), 1.0, 11)
    assert not hit and result.n_events == 0
    _, hit = cache.call(simulate, TABLE1, Road.equal(0.01, 8.0), 1.0, 11)
    assert hit


def test_directory_from_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("HALFCAR_CACHE_DIR", str(tmp_path / "env"))
    assert cache_directory() == tmp_path / "env"


def test_size_limit_evicts(tmp_path):
    cache = ResultCache(tmp_path / "small", size_limit=200_000)
    for i in range(40):
        cache.call(simulate, TABLE1, Road.equal(0.01, 5.0 + i), 1.0, 2001)
    volume = cache._open().volume()
    assert volume < 2 * 200_000 + 150_000  # diskcache culls in batches; bounded, not unbounded


def _hold_the_write_lock(directory: str, ready, release) -> None:
    """In another process: take the store's write lock (an open write transaction) until told."""
    import sqlite3

    con = sqlite3.connect(f"{directory}/cache.db", isolation_level=None)
    con.execute("BEGIN IMMEDIATE")
    ready.set()
    release.wait(60)
    con.rollback()


def test_a_store_locked_too_long_is_passed_by_not_waited_for(tmp_path, caplog):
    """A store another process keeps locked (stuck in a write) costs a call at most its timeout:
    the call computes the right result and says so, instead of retrying for ever."""
    import multiprocessing
    import time

    cache = ResultCache(tmp_path / "c", timeout=0.5)
    road = Road(0.1, 0.1, 20.0)
    first, _ = cache.call(simulate, TABLE1, road, 1.0, 101)  # the store exists, with an entry
    ctx = multiprocessing.get_context("spawn")
    ready, release = ctx.Event(), ctx.Event()
    holder = ctx.Process(target=_hold_the_write_lock, args=(str(tmp_path / "c"), ready, release))
    holder.start()
    try:
        assert ready.wait(30)
        start = time.monotonic()
        other, hit = cache.call(simulate, TABLE1, Road(0.05, 0.05, 20.0), 1.0, 101)
        took = time.monotonic() - start
        assert not hit and took < 5.0, took  # the write waits 0.5 s (a read takes no lock), not for ever
        assert other.q == pytest.approx(simulate(TABLE1, Road(0.05, 0.05, 20.0), 1.0, 101).q, abs=0)
        assert "locked" in caplog.text
        assert (tmp_path / "c" / "cache.db").exists()  # the store was left alone, not rebuilt
    finally:
        release.set()
        holder.join(30)
    again, hit = cache.call(simulate, TABLE1, road, 1.0, 101)
    assert hit and (again.q == first.q).all()


def test_a_busy_store_is_never_taken_for_a_broken_one(tmp_path, monkeypatch, caplog):
    """SQLite's own "database is locked" (a plain read, or opening the store, while another process
    holds it) leaves the store as it is: only a broken store is rebuilt."""
    import sqlite3

    import halfcar.cache as cache_module

    cache = ResultCache(tmp_path / "c", timeout=0.5)
    road = Road(0.1, 0.1, 20.0)
    kept, _ = cache.call(simulate, TABLE1, road, 1.0, 101)
    marker = tmp_path / "c" / "kept"
    marker.write_text("the store's directory")
    store = cache._open()

    def busy(*_args, **_kwargs):
        raise sqlite3.OperationalError("database is locked")

    monkeypatch.setattr(store, "get", busy)
    got, hit = cache.call(simulate, TABLE1, road, 1.0, 101)
    assert not hit and (got.q == kept.q).all() and marker.exists()  # computed; nothing removed
    assert "locked" in caplog.text
    monkeypatch.undo()
    fresh = ResultCache(tmp_path / "c", timeout=0.5)
    monkeypatch.setattr(cache_module, "ForkSafeCache", busy)  # the store cannot even be opened now
    got, hit = fresh.call(simulate, TABLE1, road, 1.0, 101)
    assert not hit and (got.q == kept.q).all() and marker.exists()
    monkeypatch.undo()
    assert fresh.call(simulate, TABLE1, road, 1.0, 101)[1]  # and once free, it is found again


def _square(x):
    return x * x


def test_a_reopened_cache_keeps_the_keys_when_the_source_changes_on_disk(tmp_path, monkeypatch):
    """A job's own connection must find what the server stored (and the server what the job
    stored) even after the package was updated in place: same keys, not a fresh fingerprint."""
    import halfcar.cache as cache_module

    server = ResultCache(tmp_path)
    server.call(_square, 3.0)
    monkeypatch.setattr(cache_module, "fingerprint", lambda: "0.0.0+edited-on-disk")
    job = server.reopened()
    assert job.lookup(_square, 3.0) == (9.0, True)
    job.call(_square, 4.0)
    assert server.lookup(_square, 4.0) == (16.0, True)
    assert not ResultCache(tmp_path).lookup(_square, 3.0)[1]  # a process started now has other keys
