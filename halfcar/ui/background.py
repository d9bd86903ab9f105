"""The background-callback manager: diskcache on one machine, Celery + Redis beyond it.

Long jobs (the design studies, dense sweeps) run as Dash background
callbacks.  By default they run in local processes through Dash's
``DiskcacheManager``; with ``HALFCAR_REDIS_URL`` set they go through Dash's
``CeleryManager`` to Celery workers, with Redis as broker and result store
-- no distribution code of our own.  Start the workers with::

    HALFCAR_REDIS_URL=redis://host:6379/0 celery -A app:celery_app worker --concurrency 2
"""

from __future__ import annotations

import logging
import os
import threading
import time
from pathlib import Path

import dash

from ..cache import cache_directory
from ..forksafe import ForkSafeCache
from .launcher import Launcher, LauncherGone, LaunchFailed, Unsendable

__all__ = ["SERVER_ENV", "JobManager", "end_with_server", "jobs_directory", "leave_running_jobs",
           "make_manager", "start_launcher"]

#: Set by the gunicorn master (gunicorn.conf.py) to its pid, inherited by workers and jobs.
SERVER_ENV = "HALFCAR_SERVER_PID"
#: How often a job checks that its server is still there [s].
SERVER_CHECK_S = 1.0
#: In a job forked by :class:`JobManager`: the pid of the server process that forked it.
_FORKED_BY: int | None = None
#: The local job manager that :func:`make_manager` made in this process.
_MANAGER: JobManager | None = None
#: The process whose watch has started (:func:`end_with_server`).
_WATCHED: int | None = None

_LOG = logging.getLogger("gunicorn.error")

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
    global _MANAGER
    jobs = ForkSafeCache(str(jobs_directory()), size_limit=256 * 2**20)
    _MANAGER = JobManager(jobs)
    return _MANAGER, None


def start_launcher(nice: int = 0) -> int | None:
    """Start the job launcher of this process's local job manager (see :mod:`.launcher`); its pid.

    None where jobs are not local (Celery) or no manager was made here.
    """
    return None if _MANAGER is None else _MANAGER.start_launcher(nice)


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

    #: The launcher that forks this process's jobs (:meth:`start_launcher`), or None: Dash forks them.
    launcher = None

    def start_launcher(self, nice: int = 0) -> int:
        """Fork the process that forks this process's jobs from now on (:mod:`halfcar.ui.launcher`); its pid.

        Called once in a gunicorn sync worker, after it has warmed up and
        before it serves (``gunicorn.conf.py``): the launcher is a copy of the
        warmed worker, and the jobs it forks inherit its niceness ``nice``.
        """
        self.launcher = Launcher(self.func_registry.__getitem__, nice=nice, on_fork=_forked_by,
                                 on_lost=self._lost)
        pid = self.launcher.start()
        _reap_earlier_jobs()
        return pid

    def call_job_fn(self, key, job_fn, args, context):
        launcher = self.launcher
        if launcher is not None and launcher.running:
            name = next((k for k, fn in self.func_registry.items() if fn is job_fn), None)
            if name is not None:
                try:
                    return launcher.launch(name, (key, self._make_progress_key(key), args, context),
                                           {"expire": self._result_expire()})
                except LauncherGone as exc:
                    _LOG.warning("halfcar: %s; this worker forks its jobs itself from now on", exc)
                except (Unsendable, LaunchFailed) as exc:
                    _LOG.warning("halfcar: the job launcher did not start a job (%s); forked here", exc)
        _forked_by(os.getpid())  # the job, a fork of this process, finds its server here
        return super().call_job_fn(key, job_fn, args, context)

    def _result_expire(self) -> float | None:
        """How long a job's result is kept [s]: Dash's rule in its own ``call_job_fn``."""
        if self.expire is None and self.cache_by is None:
            return self.UNCACHED_RESULT_EXPIRE
        return self.expire

    def _lost(self, args: tuple, text: str) -> None:
        """In a launched job that could not run: store the failure as Dash stores a job's error."""
        if args:
            self.handle.set(args[0], {"background_callback_error": {
                "msg": "the background job could not start on this server", "tb": text}},
                expire=self._result_expire())

    def terminate_job(self, job):
        import psutil

        if job is None:
            return
        try:
            process = psutil.Process(int(job))
            children = _children(process)
        except psutil.NoSuchProcess:
            return
        for proc in (*children, process):
            try:
                proc.kill()
            except psutil.NoSuchProcess:
                pass


def _reap_earlier_jobs() -> None:
    """Wait, in a thread, for the jobs this process forked itself (e.g. warming the first page).

    Dash's multiprocess children are reaped when the next one starts; with a
    launcher no next one does, and each would stay a zombie.
    """
    try:
        import multiprocess
    except ImportError:
        return
    earlier = multiprocess.active_children()
    if earlier:
        threading.Thread(target=lambda: [p.join() for p in earlier], name="halfcar-reap", daemon=True).start()


def _forked_by(pid: int) -> None:
    """Note the process that forks the next job (this one, or the launcher in the job itself)."""
    global _FORKED_BY
    _FORKED_BY = pid


def _children(process) -> list:
    """The descendants of ``process`` (a psutil.Process), from the kernel's own lists where it has them.

    psutil finds children by reading the status of every process on the
    machine; on a busy server that was a few per cent of a worker's time,
    spent at every slider move that ends a job.  Linux lists a task's
    children in ``/proc/<pid>/task/<tid>/children``.
    """
    import psutil

    found: list[int] = []
    todo = [process.pid]
    try:
        while todo:
            pid = todo.pop()
            for tid in os.listdir(f"/proc/{pid}/task"):
                with open(f"/proc/{pid}/task/{tid}/children") as listing:
                    kids = [int(k) for k in listing.read().split()]
                found += kids
                todo += kids
    except OSError:  # not Linux, no such list, or a task gone meanwhile: psutil's way
        return process.children(recursive=True)
    out = []
    for pid in found:
        try:
            out.append(psutil.Process(pid))
        except psutil.NoSuchProcess:
            pass
    return out


def leave_running_jobs() -> int:
    """Let this process exit without waiting for the jobs it started; how many it leaves.

    Dash starts a local job as a ``multiprocess.Process``, and at exit that
    library joins every child it started.  Forgetting them (the library
    keeps them in a module-level set) lets a worker go at once; the jobs
    finish on their own and store their results where every worker reads
    them.  The jobs of this process's launcher are counted too, and the
    launcher is told to exit (they run on without it).
    """
    left = 0
    launcher = _MANAGER.launcher if _MANAGER is not None else None
    if launcher is not None:  # its jobs run on after it exits
        try:
            left += len(launcher.jobs())
        finally:
            launcher.close()
    try:
        from multiprocess import process
    except ImportError:
        return left
    children = getattr(process, "_children", None)
    if not isinstance(children, set):
        return left
    left += len(children)
    children.clear()
    return left


def end_with_server() -> None:
    """In a job: end this process once the server that started it has stopped.

    The server is ``$HALFCAR_SERVER_PID`` (gunicorn's master: a worker that is
    replaced leaves its jobs to finish) or, without that variable, the process
    that forked the job (:class:`JobManager`: the development server).  A
    thread checks every :data:`SERVER_CHECK_S` s.  Without the second, the
    jobs of a stopped development server went on computing (and holding their
    job slots) for as long as their work took.  Anywhere else (a Celery
    worker, a job run in the calling process) nothing is watched, and a
    process watches once.
    """
    global _WATCHED
    if _WATCHED == os.getpid():
        return
    text = os.environ.get(SERVER_ENV, "")
    if text.isdigit():
        import psutil

        server = int(text)

        def alive() -> bool:
            return psutil.pid_exists(server)
    elif _FORKED_BY is not None and _FORKED_BY != os.getpid():
        forked_by = _FORKED_BY

        def alive() -> bool:
            return os.getppid() == forked_by
    else:
        return
    _WATCHED = os.getpid()

    def watch() -> None:
        while alive():
            time.sleep(SERVER_CHECK_S)
        os._exit(0)  # nobody is left to read the result

    threading.Thread(target=watch, name="halfcar-server-watch", daemon=True).start()
