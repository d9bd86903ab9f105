"""What the views with a background job share: its controls, its callback settings, its progress reports.

The bifurcation diagram and the periodicity map each run as a Dash
background callback with a Compute and a Cancel button, a progress bar with
a line of text, and progress reports from the computation's threads.  The
pieces here are built from the four ids of a view's controls.

How a job's last word reaches the page: the page polls the job every
:data:`POLL_MS` ms and applies the latest report.  A poll answered just
before a Cancel took effect could otherwise leave "k of n" on screen, and a
job faster than one poll would never show its "done".  So the *stopped* text
is the progress default, which Dash applies on Cancel and again when the
job has ended, and a finished job returns its last report with its figure,
which the page applies after that default.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from dash import Input, Output, html

from ..background import end_with_server, jobs_directory
from ..slots import job_slot, slot_count

__all__ = ["JOB_NICE", "POLL_MS", "PROGRESS_EVERY", "Reports", "SetProgress", "clicked", "job_controls",
           "job_outputs", "job_process", "job_settings", "lower_priority", "run_job", "throttled"]

#: How often the page asks for a job's progress [ms] (each ask is a request to a worker).
POLL_MS = 250
#: Least time between two progress reports of a job [s] (each is a write to the job store).
PROGRESS_EVERY = 0.08

#: The niceness of a job's process: the answers to slider moves come first on a busy server.
JOB_NICE = 10
#: What a job's progress line says while it waits for a slot.
WAITING_TEXT = "waiting for a free core…"

SetProgress = Callable[[tuple[int, int, str]], None]


def lower_priority() -> None:
    """Run this process at :data:`JOB_NICE` at least: called first in every job, in its own process.

    A job (the frequency view's fill, a diagram, a map) takes 0.2 s to minutes
    of CPU; the request that a student's slider move sends takes milliseconds
    and should not wait behind it.  Dash runs each job in a process of its
    own (or a Celery worker), so only the job is lowered.  At most
    :func:`~halfcar.ui.slots.slot_count` jobs compute at once
    (:func:`job_process`), so the lowered jobs together stay a small share of
    the cores.  Not the idle scheduling class: a job holds the job store's SQLite write lock while it
    reports, and a worker waiting for that lock then waited for a job that
    never got a core (measured: workers timed out in a lecture-hall load test).
    """
    try:
        if os.getpriority(os.PRIO_PROCESS, 0) < JOB_NICE:
            os.setpriority(os.PRIO_PROCESS, 0, JOB_NICE)
    except (AttributeError, OSError):  # no such call on this platform, or not allowed: run as is
        pass


@contextmanager
def job_process(waiting: Callable[[], None] | None = None) -> Iterator[None]:
    """The frame of every job's computation: at low priority (:func:`lower_priority`), in a job slot.

    The block runs once one of the machine's job slots (:mod:`halfcar.ui.slots`)
    is free; ``waiting`` is called once if it has to wait for one.  The job
    also ends when its server stops (:func:`~halfcar.ui.background.end_with_server`).
    """
    lower_priority()
    end_with_server()
    with job_slot(jobs_directory() / "slots", slot_count(), waiting):
        yield


def job_controls(run: str, cancel: str, bar: str, text: str, run_title: str, cancel_title: str) -> list:
    """The Compute and Cancel buttons and the progress bar with its line of text."""
    return [
        html.Button("Compute", id=run, n_clicks=0, className="study-run", title=run_title),
        html.Button("Cancel", id=cancel, n_clicks=0, disabled=True, className="study-cancel",
                    title=cancel_title),
        html.Label(className="study-progress", children=[
            html.Progress(id=bar, value=0, max=1),
            html.Span("", id=text, className="study-progress-text", role="status"),
        ]),
    ]


def job_settings(run: str, cancel: str, bar: str, text: str, stopped: str) -> dict[str, Any]:
    """The keyword arguments of the job's ``@callback``: background, polling, running, progress, cancel.

    ``stopped`` is the text once a job ended without a result (cancelled);
    the bar then reads 0.
    """
    return {
        "background": True,
        "interval": POLL_MS,
        "running": [
            (Output(run, "disabled"), True, False),
            (Output(cancel, "disabled"), False, True),
            (Output(run, "children"), "Computing…", "Compute"),
        ],
        "progress": [Output(bar, "value"), Output(bar, "max"), Output(text, "children")],
        "progress_default": [0, 1, stopped],
        "cancel": [Input(cancel, "n_clicks")],
    }


def job_outputs(bar: str, text: str) -> list[Output]:
    """The outputs, after the figure, that carry a finished job's last report (see :class:`Reports`)."""
    return [Output(bar, "value", allow_duplicate=True), Output(bar, "max", allow_duplicate=True),
            Output(text, "children", allow_duplicate=True)]


class Reports:
    """A ``set_progress`` that passes each report on and keeps the last, for the job's own answer.

    :meth:`last` is ``(done, total, text)`` of the last report, or an empty
    bar and no text if there was none (a job that was not asked for).
    """

    def __init__(self, set_progress: SetProgress) -> None:
        self._set = set_progress
        self._last: tuple[int, int, str] = (0, 1, "")

    def __call__(self, report: tuple[int, int, str]) -> None:
        self._last = report
        self._set(report)

    def last(self) -> tuple[int, int, str]:
        return self._last


def run_job(body: Callable[..., Any], set_progress: SetProgress, *args: Any) -> tuple:
    """``body(reports, *args)`` in :func:`job_process`: its figure, then its last report.

    (The report goes to :func:`job_outputs`.)
    """
    reports = Reports(set_progress)
    with job_process(lambda: reports((0, 1, WAITING_TEXT))):
        return body(reports, *args), *reports.last()


def clicked(n_clicks: Any) -> bool:
    """Whether a button's ``n_clicks`` says it was really pressed (a positive int, not a forged value)."""
    return isinstance(n_clicks, int) and not isinstance(n_clicks, bool) and n_clicks > 0


def throttled(set_progress: SetProgress,
              describe: Callable[[int, int, float], str]) -> Callable[[int, int], bool]:
    """A ``progress(done, total)`` that reports at most every :data:`PROGRESS_EVERY` s, and always the last.

    ``describe(done, total, elapsed)`` words a report; it may be called from
    several threads.  It never cancels: Dash ends a cancelled job itself.
    """
    lock = threading.Lock()
    last = [0.0]
    start = time.perf_counter()

    def progress(done: int, total: int) -> bool:
        now = time.perf_counter()
        with lock:
            if done < total and now - last[0] < PROGRESS_EVERY:
                return True
            last[0] = now
        set_progress((done, total, describe(done, total, now - start)))
        return True

    return progress
