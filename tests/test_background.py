"""Ending a local job: the job and everything it started get SIGKILL, found without a scan of the machine."""

from __future__ import annotations

import multiprocessing
import time

import psutil

from halfcar.ui.background import JobManager, _children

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
