"""Test helpers: take a machine's job slots from other processes; a local job's pid from its handle."""

from __future__ import annotations

import contextlib
import multiprocessing
from collections.abc import Iterator
from pathlib import Path

from halfcar.ui.slots import job_slot

_CTX = multiprocessing.get_context("fork")


def _hold(directory: Path, slots: int, held, release) -> None:
    with job_slot(directory, slots):
        held.set()
        release.wait(120)


@contextlib.contextmanager
def holding_slots(directory: Path, slots: int) -> Iterator[None]:
    """Every one of ``slots`` slots in ``directory`` held by a process of its own while the block runs.

    (A slot belongs to a process: one process cannot hold two of the same directory.)
    """
    release = _CTX.Event()
    held = [_CTX.Event() for _ in range(slots)]
    holders = [_CTX.Process(target=_hold, args=(directory, slots, h, release)) for h in held]
    for p in holders:
        p.start()
    try:
        assert all(h.wait(30) for h in held), "the slots were not taken"
        yield
    finally:
        release.set()
        for p in holders:
            p.join(timeout=30)


def job_pid(job) -> int:
    """The process of a local (diskcache) job: its handle is ``"pid~signature"``."""
    return int(job.job.split("~")[0])
