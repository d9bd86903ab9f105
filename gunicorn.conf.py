"""gunicorn settings for ``gunicorn app:server`` (read from the working directory).

Environment:
    HALFCAR_BIND      address to bind (default 127.0.0.1:8050; the container sets 0.0.0.0:8050)
    WEB_CONCURRENCY   worker processes (default 2, one per core here)
"""

import os

# BLAS on one thread in every worker (read by numpy when a worker imports the app): see app.py.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

bind = os.environ.get("HALFCAR_BIND", "127.0.0.1:8050")
workers = int(os.environ.get("WEB_CONCURRENCY", "2"))
# Sync workers: a request is a burst of compiled numerics; a sweep runs its
# blocks on the worker's own threads (the kernel releases the GIL).
worker_class = "sync"
# The longest request is a sweep at the full step budget (5e7 steps, about
# 15 s on one core); anything longer runs as a background job.
timeout = 60
graceful_timeout = 30
keepalive = 5
# Import the app in each worker after the fork, never in the master: each
# worker opens its own result-cache connections (SQLite, Redis), which must
# not be shared across a fork.
preload_app = False
# A worker is replaced after this many requests (a guard against slow leaks).
# Every poll of a background job is a request: a lecture hall makes about 100
# a second, and at 2000 both workers were replaced every half minute, at
# nearly the same time.  The jitter staggers the two.
max_requests = 20000
max_requests_jitter = 10000
accesslog = "-"
errorlog = "-"
loglevel = "info"


def pre_request(worker, req):
    """gunicorn's debug line, and the note for the prompt close (halfcar/ui/closing.py)."""
    from halfcar.ui import closing

    closing.pre_request(worker, req)


def post_request(worker, req, environ, resp):
    """Note whether the request's body was read whole: then a sync worker closes without lingering."""
    from halfcar.ui import closing

    closing.post_request(worker, req, environ, resp)


def post_worker_init(worker):
    """Load the compiled kernels from the disk cache and open the first page once, then freeze the heap.

    ``gc.freeze()`` moves everything the app and the kernels hold after start-up
    (~200,000 objects: Dash, plotly, numba) out of the collector's reach, so that a
    full collection during a request walks only what requests made (~90 ms -> ~1 ms).
    """
    import gc

    from halfcar.ui.warm import warm_page
    from halfcar.warmup import warm_up

    warm_up()
    try:  # the first page once, through the app itself: no visitor pays it
        worker.log.info("halfcar kernels ready, first page warmed in %.1f s", warm_page(worker.wsgi))
    except Exception as exc:  # a page that fails here fails for visitors too: serve, and say so
        worker.log.warning("halfcar: warming the first page failed (%s); serving anyway", exc)
    gc.collect()
    gc.freeze()
    from halfcar.ui.background import start_launcher
    from halfcar.ui.views.jobs import JOB_NICE

    launcher = start_launcher(nice=JOB_NICE)  # forks the jobs from now on: the worker never forks again
    if launcher is not None:
        worker.log.info("halfcar: job launcher %d forks this worker's background jobs", launcher)
    from halfcar.ui import closing

    if closing.install(worker):  # the sync worker closes a finished connection without lingering
        worker.log.debug("halfcar: prompt connection close installed")


def on_starting(server):
    """Name the server to the jobs its workers will start: they end when it ends (see worker_exit)."""
    from halfcar.ui.background import SERVER_ENV

    os.environ[SERVER_ENV] = str(os.getpid())


def worker_exit(server, worker):
    """A worker that goes (replaced after max_requests, or stopped) does not wait for its jobs.

    Its jobs' results go to the job store that every worker reads, so they
    finish on their own; a job whose server has stopped ends itself
    (:func:`halfcar.ui.background.end_with_server`).  Waiting for them held
    an exiting worker for up to a job's length: in a lecture-hall load test
    both workers were gone for 12 s.
    """
    from halfcar.ui.background import leave_running_jobs

    left = leave_running_jobs()
    if left:
        worker.log.info("halfcar: %d background job(s) left to finish on their own", left)
