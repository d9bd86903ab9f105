"""Job slots: at most a few background jobs compute at once on one machine; the others wait asleep.

Every job (the frequency view's fill, a bifurcation diagram, a map) is a
process of its own, started by a slider move.  In a lecture hall dozens are
started per second; run all at once they share the cores with the workers
that answer the slider moves, and each of them finishes later than if they
had queued.  A job therefore computes only while it holds one of
:func:`slot_count` slots: an exclusive POSIX record lock (``lockf``) on a
file in the job directory.  Such a lock belongs to the process that took
it: a process forked from it (a worker forks every job) does not inherit
it, as it would an ``flock`` -- a job forked while its parent held every
slot would otherwise wait for itself.  The kernel releases the lock when
the process ends, however it ends (a job ended by a newer change gets
SIGKILL), so a slot can never leak.  One process takes one slot (a second
lock of the same file in the same process would not conflict with its first).
A waiting job sleeps; if the page moves on meanwhile, it is ended before it
has cost anything.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

try:
    import fcntl
except ImportError:  # not on POSIX: no slots, every job computes at once
    fcntl = None

__all__ = ["SLOTS_ENV", "job_slot", "slot_count"]

#: The environment variable that sets the number of slots (default: the machine's cores).
SLOTS_ENV = "HALFCAR_JOB_SLOTS"
log = logging.getLogger(__name__)

#: How often a waiting job tries the slots again [s].
RETRY_S = 0.02


def slot_count() -> int:
    """``$HALFCAR_JOB_SLOTS`` (a positive integer), else the number of cores this process may use.

    Raises
    ------
    ValueError
        the variable is set to something that is not a positive integer.
    """
    text = os.environ.get(SLOTS_ENV, "").strip()
    if not text:
        try:
            return max(1, len(os.sched_getaffinity(0)))
        except AttributeError:
            return max(1, os.cpu_count() or 1)
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise ValueError(f"{SLOTS_ENV} must be a positive integer (jobs computing at once), got {text!r}")
    return value


@contextmanager
def job_slot(directory: Path, slots: int, waiting: Callable[[], None] | None = None) -> Iterator[int | None]:
    """Hold one of ``slots`` slots in ``directory`` while the block runs; wait (asleep) for a free one.

    Parameters
    ----------
    directory : Path
        where the slot files live (created if missing); every process that
        shares it shares the slots.
    slots : int
        how many holders at once (>= 1).
    waiting : callable, optional
        called once if no slot is free at the first try (e.g. to say "waiting" on the page).

    Yields
    ------
    int or None
        the slot held, or None where there are no slots (not POSIX, or the
        directory cannot be written: said in a warning, and the block runs).
    """
    try:
        if fcntl is None:
            raise OSError("no POSIX record locks here")
        directory.mkdir(parents=True, exist_ok=True)
        fds = [os.open(directory / f"slot-{slot}", os.O_RDWR | os.O_CREAT, 0o600) for slot in range(slots)]
    except OSError as exc:  # no slots to be had (read-only, not POSIX): compute rather than fail the job
        log.warning("halfcar: no job slots in %s (%s); computing without one", directory, exc)
        yield None
        return
    try:
        held = _lock_one(fds, waiting)
        for slot, fd in enumerate(fds):  # the others' files: closing them touches no lock of ours
            if slot != held:
                os.close(fd)
        fds = [fds[held]]
        yield held
    finally:
        for fd in fds:
            os.close(fd)  # the held one's close releases its lock


def _lock_one(fds: list[int], waiting: Callable[[], None] | None) -> int:
    """Lock one of the slot files ``fds`` (a slot's index), trying them all every :data:`RETRY_S` s."""
    told = False
    while True:
        for slot, fd in enumerate(fds):
            try:
                fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                return slot
            except OSError:  # held by another process (EACCES or EAGAIN)
                continue
        if waiting is not None and not told:
            told = True
            waiting()
        time.sleep(RETRY_S)
