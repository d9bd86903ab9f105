"""The background-callback manager: diskcache on one machine, Celery + Redis beyond it.

Long jobs (the design studies, dense sweeps) run as Dash background
callbacks.  By default they run in local processes through Dash's
``DiskcacheManager``; with ``HALFCAR_REDIS_URL`` set they go through Dash's
``CeleryManager`` to Celery workers, with Redis as broker and result store
-- no distribution code of our own.  Start the workers with::

    HALFCAR_REDIS_URL=redis://host:6379/0 celery -A app:celery_app worker --concurrency 2
"""

from __future__ import annotations

import os
from pathlib import Path

import dash

from ..cache import cache_directory
from ..forksafe import ForkSafeCache

__all__ = ["JobManager", "jobs_directory", "make_manager"]

#: A job's wall-time limit [s]: the largest study is well under a minute.
JOB_TIME_LIMIT = 600


def jobs_directory() -> Path:
    """``$HALFCAR_JOBS_DIR``, else a ``-jobs`` sibling of the result cache directory."""
    env = os.environ.get("HALFCAR_JOBS_DIR")
    if env:
        return Path(env)
    results = cache_directory()
    return results.with_name(results.name + "-jobs")


def make_manager():
    """``(manager, celery_app)``: Celery if ``HALFCAR_REDIS_URL`` is set, else diskcache and None."""
    url = os.environ.get("HALFCAR_REDIS_URL")
    if url:
        from celery import Celery

        celery_app = Celery("halfcar", broker=url, backend=url)
        celery_app.conf.update(
            task_time_limit=JOB_TIME_LIMIT,
            worker_prefetch_multiplier=1,
            result_expires=3600,
            broker_connection_retry_on_startup=True,
        )
        return dash.CeleryManager(celery_app), celery_app
    # the job store is read by the server's threads while a job forks: see halfcar.forksafe
    jobs = ForkSafeCache(str(jobs_directory()), size_limit=256 * 2**20)
    return JobManager(jobs), None


class JobManager(dash.DiskcacheManager):
    """Dash's DiskcacheManager, ending a job with a kill that neither waits nor holds the job store.

    Dash 4.5 ends a job (a Cancel, a newer request for the same output, a
    result read) inside a write transaction of the job store, waiting up to
    1 s for the process to go.  A job runs at low priority (it exits when a
    core is free), so on a busy server every ended job held the worker, and
    the store for the other workers, for that second: in a lecture-hall load
    test the slider answers took seconds.  It also listed the job's children
    after checking that it exists, so a job exiting in between answered the
    page's poll with HTTP 500.  Here the job and its children get SIGKILL and
    the worker goes on; the exited job is reaped at the next job's start.
    """

    def terminate_job(self, job):
        import psutil

        if job is None:
            return
        try:
            process = psutil.Process(int(job))
            children = process.children(recursive=True)
        except psutil.NoSuchProcess:
            return
        for proc in (*children, process):
            try:
                proc.kill()
            except psutil.NoSuchProcess:
                pass
