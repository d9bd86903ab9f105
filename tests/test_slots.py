"""Job slots: at most n holders at once across processes; a waiter is told; a killed holder frees its slot."""

from __future__ import annotations

import multiprocessing
import os
import signal
import time

import pytest

from halfcar.ui.slots import SLOTS_ENV, job_slot, slot_count

pytestmark = pytest.mark.skipif(os.name != "posix", reason="slots are flock files: POSIX only")

CTX = multiprocessing.get_context("fork")


def _hold(directory, slots, hold_s, log, held=None):
    """Hold a slot for ``hold_s`` s; append (start, end, told-to-wait) to ``log``."""
    told = []
    with job_slot(directory, slots, lambda: told.append(True)):
        start = time.monotonic()
        if held is not None:
            held.set()
        time.sleep(hold_s)
        log.put((start, time.monotonic(), bool(told)))


def test_slot_count_reads_the_environment(monkeypatch):
    monkeypatch.setenv(SLOTS_ENV, "3")
    assert slot_count() == 3
    monkeypatch.delenv(SLOTS_ENV)
    assert slot_count() == len(os.sched_getaffinity(0))
    for bad in ("0", "-2", "two", "1.5"):
        monkeypatch.setenv(SLOTS_ENV, bad)
        with pytest.raises(ValueError, match=SLOTS_ENV):
            slot_count()


@pytest.mark.parametrize("slots", [1, 2])
def test_no_more_than_n_hold_at_once_and_the_waiters_are_told(tmp_path, slots):
    log = CTX.Queue()
    procs = [CTX.Process(target=_hold, args=(tmp_path, slots, 0.3, log)) for _ in range(4)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(timeout=30)
        assert p.exitcode == 0
    spans = [log.get(timeout=5) for _ in procs]
    for start, _, _ in spans:  # at any holder's start, fewer than n others hold a slot
        others = sum(s < start < e for s, e, _ in spans)
        assert others < slots, spans
    assert sum(told for *_, told in spans) >= len(procs) - slots  # those that had to wait were told


def test_a_killed_holder_frees_its_slot(tmp_path):
    log = CTX.Queue()
    held = CTX.Event()
    holder = CTX.Process(target=_hold, args=(tmp_path, 1, 600.0, log, held))
    holder.start()
    assert held.wait(30)
    waiter = CTX.Process(target=_hold, args=(tmp_path, 1, 0.0, log))
    waiter.start()
    time.sleep(0.3)
    assert waiter.is_alive()  # waiting for the one slot
    os.kill(holder.pid, signal.SIGKILL)  # as the server ends a job that a newer change replaced
    killed_at = time.monotonic()
    waiter.join(timeout=30)
    assert waiter.exitcode == 0
    start, _, told = log.get(timeout=5)
    assert told and start - killed_at < 5.0
    holder.join(timeout=5)


def _hold_then_fork(directory, log, released):
    """Hold the only slot, fork a job that waits for it, release it while staying alive (a worker)."""
    with job_slot(directory, 1):
        job = CTX.Process(target=_hold, args=(directory, 1, 0.0, log))
        job.start()
        time.sleep(0.5)
    released.set()
    job.join(timeout=30)
    log.put(("job exit code", job.exitcode))


def test_a_forked_child_does_not_inherit_its_parents_slot(tmp_path):
    log = CTX.Queue()
    released = CTX.Event()
    parent = CTX.Process(target=_hold_then_fork, args=(tmp_path, log, released))
    parent.start()
    assert released.wait(30)
    released_at = time.monotonic()
    start, _, told = log.get(timeout=30)  # the job got the slot once its parent let go (not before)
    assert told and start >= released_at - 0.1
    assert log.get(timeout=30) == ("job exit code", 0)
    parent.join(timeout=30)


def test_without_a_writable_directory_the_job_computes_and_says_so(tmp_path, caplog):
    blocked = tmp_path / "a-file"
    blocked.write_text("not a directory")
    with caplog.at_level("WARNING"), job_slot(blocked / "slots", 2) as slot:
        assert slot is None
    assert "no job slots" in caplog.text
