"""diskcache stores that a fork never catches in the middle of an SQLite call.

The dashboard's background jobs are processes forked from a server whose
other threads read and write diskcache stores (the result cache, the job
store).  SQLite holds process-wide mutexes inside a call and registers
nothing for a fork: a child forked while another thread is inside SQLite
inherits the mutex locked and hangs on its own first call.  Measured with
four threads writing a store while the main thread forked 40 children that
each wrote one entry: 25 of the 40 hung.

So every call of a :class:`ForkSafeCache` holds :data:`SQLITE_LOCK`, and
:func:`os.register_at_fork` makes a fork of this process wait for it, so no
thread is inside SQLite when the process forks (0 of 100 hung, same test;
``tests/test_forksafe.py``).
"""

from __future__ import annotations

import contextlib
import functools
import os
import threading
from collections.abc import Iterator

import diskcache

__all__ = ["SQLITE_LOCK", "ForkSafeCache"]

#: Held by every call of a :class:`ForkSafeCache`, and by a fork of this process for its duration.
SQLITE_LOCK = threading.RLock()
# In the child only the forking thread lives on: it held the lock for the fork, and releases it.
os.register_at_fork(before=SQLITE_LOCK.acquire, after_in_parent=SQLITE_LOCK.release,
                    after_in_child=SQLITE_LOCK.release)

#: The calls of a store that reach SQLite (all that the dashboard and Dash's job manager use, and more).
_CALLS = ("__init__", "get", "set", "add", "delete", "touch", "pop", "incr", "decr", "read", "clear",
          "cull", "expire", "evict", "check", "volume", "stats", "close", "__getitem__", "__setitem__",
          "__delitem__", "__contains__", "__len__")


def _holding_the_lock(method):
    @functools.wraps(method)
    def call(self, *args, **kwargs):
        with SQLITE_LOCK:
            return method(self, *args, **kwargs)

    return call


class ForkSafeCache(diskcache.Cache):
    """A :class:`diskcache.Cache` whose calls hold :data:`SQLITE_LOCK` (see the module's text)."""

    @contextlib.contextmanager
    def transact(self, retry: bool = False) -> Iterator[None]:
        """As :meth:`diskcache.Cache.transact`, holding the lock for the whole transaction."""
        with SQLITE_LOCK, super().transact(retry):
            yield


for _name in _CALLS:
    setattr(ForkSafeCache, _name, _holding_the_lock(getattr(diskcache.Cache, _name)))
