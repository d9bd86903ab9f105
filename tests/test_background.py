"""Ending a local job: the job and everything it started get SIGKILL, found without a scan of the machine;
and a job whose server has stopped ends by itself."""

from __future__ import annotations

import multiprocessing
import os
import signal
import time

import psutil

from halfcar.ui import background
from halfcar.ui.background import SERVER_ENV, JobManager, _children, end_with_server

CTX = multiprocessing.get_context("fork")


def _grandchild():
    time.sleep(120)


def _job(started):
    kids = [CTX.Process(target=_grandchild) for _ in range(2)]
    for k in kids:
        k.start()
    started.set()
    time.sleep(120)


def test_the_descendants_are_psutils_and_terminate_job_kills_them_all():
    started = CTX.Event()
    job = CTX.Process(target=_job, args=(started,))
    job.start()
    try:
        assert started.wait(30)
        proc = psutil.Process(job.pid)
        ours = sorted(p.pid for p in _children(proc))
        assert len(ours) == 2 and ours == sorted(p.pid for p in proc.children(recursive=True))
        tree = [proc, *proc.children(recursive=True)]
        JobManager.terminate_job(None, str(job.pid))  # the handle Dash keeps is the pid
        _, alive = psutil.wait_procs(tree, timeout=20)
        assert not [p for p in alive if p.status() != psutil.STATUS_ZOMBIE]
    finally:
        job.kill()
        job.join(timeout=10)


def test_a_job_that_is_gone_is_no_error():
    job = CTX.Process(target=time.sleep, args=(0,))
    job.start()
    job.join(timeout=10)
    JobManager.terminate_job(None, str(job.pid))  # reaped already: nothing to do, nothing raised
    JobManager.terminate_job(None, None)


def _server_with_a_job(pids, manager=True):
    """A development server: it forks a job (as Dash's job manager does) and goes on serving.

    ``manager=False``: a process that is not a job (a Celery pool's task) under a parent that goes.
    """
    if manager:
        background._FORKED_BY = os.getpid()  # as JobManager.call_job_fn does before its fork
    job = os.fork()
    if job == 0:
        end_with_server()
        time.sleep(120)  # a long computation
        os._exit(1)
    pids.put(job)
    time.sleep(120)


def _gone(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() == psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return True


def test_a_job_of_a_stopped_development_server_ends_by_itself(monkeypatch):
    monkeypatch.delenv(SERVER_ENV, raising=False)  # no gunicorn master to watch: the job's parent is
    monkeypatch.setattr(background, "SERVER_CHECK_S", 0.1)
    pids = CTX.Queue()
    server = CTX.Process(target=_server_with_a_job, args=(pids,))
    server.start()
    job = pids.get(timeout=30)
    try:
        time.sleep(0.5)
        assert not _gone(job)  # it computes while its server runs
        os.kill(server.pid, signal.SIGKILL)  # the server stops (Ctrl-C, a crash)
        deadline = time.monotonic() + 10
        while not _gone(job) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _gone(job), "the job went on computing after its server had stopped"
    finally:
        server.join(10)
        if not _gone(job):
            os.kill(job, signal.SIGKILL)


def test_a_process_not_forked_as_a_job_is_not_ended_with_its_parent(monkeypatch):
    monkeypatch.delenv(SERVER_ENV, raising=False)
    monkeypatch.setattr(background, "SERVER_CHECK_S", 0.1)
    monkeypatch.setattr(background, "_FORKED_BY", None)
    pids = CTX.Queue()
    parent = CTX.Process(target=_server_with_a_job, args=(pids, False))
    parent.start()
    other = pids.get(timeout=30)
    try:
        os.kill(parent.pid, signal.SIGKILL)
        time.sleep(1.0)
        assert not _gone(other)  # e.g. a Celery worker whose shell went: it is not ours to end
    finally:
        parent.join(10)
        os.kill(other, signal.SIGKILL)
