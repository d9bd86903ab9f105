"""A fork of a process whose threads use the stores never leaves the child hung in SQLite (halfcar.forksafe).

The oracle is the child itself: forked while four threads write the same
store, it writes one entry and exits; with plain ``diskcache.Cache`` stores
most such children hang on that write (measured: 25 of 40), with
:class:`ForkSafeCache` none may.  Run in a fresh interpreter: this test
process has threads of its own.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import diskcache

from halfcar.forksafe import SQLITE_LOCK, ForkSafeCache

STRESS = textwrap.dedent("""
    import os, sys, threading, time
    from halfcar.forksafe import ForkSafeCache

    cache = ForkSafeCache(sys.argv[1])
    stop = threading.Event()

    def write(i):
        n = 0
        while not stop.is_set():
            cache.set(f"k{i}-{n % 50}", b"x" * 2000)
            cache.get(f"k{i}-{(7 * n) % 50}")
            n += 1

    for i in range(4):
        threading.Thread(target=write, args=(i,), daemon=True).start()
    time.sleep(0.2)
    hung = 0
    for j in range(int(sys.argv[2])):
        pid = os.fork()
        if pid == 0:
            cache.set(f"child-{j}", j)
            os._exit(0 if cache.get(f"child-{j}") == j else 3)
        deadline = time.monotonic() + 3.0
        while not os.waitpid(pid, os.WNOHANG)[0]:
            if time.monotonic() > deadline:
                hung += 1
                os.kill(pid, 9)
                os.waitpid(pid, 0)
                break
            time.sleep(0.002)
    stop.set()
    print(hung)
""")


def test_children_forked_amid_writes_finish(tmp_path):
    out = subprocess.run([sys.executable, "-c", STRESS, str(tmp_path / "store"), "60"], capture_output=True,
                         text=True, timeout=240)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "0", out.stdout  # children hung in SQLite


def test_every_call_and_a_whole_transaction_hold_the_lock(tmp_path):
    cache = ForkSafeCache(str(tmp_path / "store"))
    seen = []

    class Probe(diskcache.Disk):
        def store(self, *args, **kwargs):
            seen.append(SQLITE_LOCK._is_owned())
            return super().store(*args, **kwargs)

    probed = ForkSafeCache(str(tmp_path / "probed"), disk=Probe)
    probed.set("a", 1)
    with cache.transact():
        assert SQLITE_LOCK._is_owned()
        cache.set("b", 2)
    assert not SQLITE_LOCK._is_owned()
    assert seen == [True] and cache.get("b") == 2 and probed.get("a") == 1
