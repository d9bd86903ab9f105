"""A process that forks a server worker's background jobs, so that the worker never forks.

Dash starts each local background job (the frequency view's steady fill, a
bifurcation diagram, a lift-off map) as a fork of the process that answered
the request.  A dashboard worker holds about 300 MB (Dash, plotly, numba's
compiled kernels), and forking it is not cheap: measured on a warmed app,
12 ms per fork, and the next page answered 16 ms slower while the child
lived (every page the worker writes is copied once more, copy-on-write).  In
the lecture-hall load test about half of all slider moves start a job, so a
worker spent a quarter of its time on forks while requests queued behind it.

So a sync gunicorn worker forks once, right after it has warmed up: the
*launcher*, a copy of the warmed worker that serves nobody and touches
nothing.  From then on :class:`~halfcar.ui.background.JobManager` sends the
launcher each job (the name of its registered function and its arguments,
pickled, over a socket pair) and gets the job's pid back.  The launcher
keeps one process forked in advance, waiting on a pipe for its job: it
hands the job to that spare, answers with its pid, and only then forks the
next spare while nobody waits (the spare lowers itself to the jobs'
niceness at once; the launcher keeps the worker's, so that a request that
comes while it forks waits no longer than a fork).  So the worker waits a
pipe's round trip instead of a fork, and its pages are copied at most once.  The job
is the same code in the same kind of process as before: a fork of the
warmed app.

The launcher ignores SIGCHLD (the kernel reaps its jobs: a job that ends is
gone, never a zombie), and exits when its worker's end of the socket closes
(the worker exited or was killed); its running jobs finish on their own and
store their results where every worker reads them, as a replaced worker's
did before.  Anything the launcher cannot do -- a job whose arguments do not
pickle, a launcher that is gone -- falls back to Dash's own fork.
"""

from __future__ import annotations

import os
import pickle
import signal
import socket
import struct
import sys
import threading
import traceback
from collections.abc import Callable
from typing import Any

__all__ = ["LAUNCH_TIMEOUT", "LaunchFailed", "Launcher", "LauncherGone", "Unsendable"]

#: Longest wait for the launcher's answer [s]: it answers in a pipe's round trip, or forks (~12 ms).
LAUNCH_TIMEOUT = 2.0

_LENGTH = struct.Struct("!Q")


class LauncherGone(RuntimeError):
    """The launcher process is not there (any more), or did not answer: it is not used again."""


class LaunchFailed(RuntimeError):
    """The launcher could not fork this job (it goes on serving)."""


class Unsendable(ValueError):
    """A job's arguments do not pickle: nothing was sent."""


def _send(sock: socket.socket, payload: bytes) -> None:
    sock.sendall(_LENGTH.pack(len(payload)) + payload)


def _receive(sock: socket.socket) -> bytes | None:
    """One message, or None once the other end has closed."""
    head = _exactly(sock, _LENGTH.size)
    if head is None:
        return None
    body = _exactly(sock, _LENGTH.unpack(head)[0])
    return body


def _exactly(sock: socket.socket, n: int) -> bytes | None:
    chunks, got = [], 0
    while got < n:
        chunk = sock.recv(n - got)
        if not chunk:
            return None
        chunks.append(chunk)
        got += len(chunk)
    return b"".join(chunks)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _read_all(fd: int) -> bytes:
    chunks = []
    while chunk := os.read(fd, 1 << 16):
        chunks.append(chunk)
    os.close(fd)
    return b"".join(chunks)


class Launcher:
    """The worker's end of a launcher process: :meth:`start` it once, then :meth:`launch` jobs.

    Parameters
    ----------
    lookup : callable
        ``lookup(name)`` -> the job function registered under ``name``, called
        in the launcher's forks (a copy of the worker: the same registry).
    nice : int
        the niceness of every job (and spare) it forks.
    on_fork : callable, optional
        called first in every forked job, with the launcher's pid.
    on_lost : callable, optional
        ``on_lost(args, text)`` in a job whose function cannot be found or
        that fails before it runs: it can record the failure where the
        worker looks for the job's result (``text``: the traceback).
    """

    def __init__(self, lookup: Callable[[str], Callable[..., Any]], nice: int = 0,
                 on_fork: Callable[[int], None] | None = None,
                 on_lost: Callable[[tuple, str], None] | None = None):
        self.lookup, self.nice, self.on_fork, self.on_lost = lookup, nice, on_fork, on_lost
        self.pid: int | None = None
        self._sock: socket.socket | None = None
        self._lock = threading.Lock()
        self._owner = os.getpid()

    @property
    def running(self) -> bool:
        return self._sock is not None

    def start(self) -> int:
        """Fork the launcher process; its pid."""
        ours, theirs = socket.socketpair()
        pid = os.fork()
        if pid == 0:  # the launcher
            ours.close()
            code = 1
            try:
                self._serve(theirs)
                code = 0
            except BaseException:
                traceback.print_exc(file=sys.stderr)
            finally:
                os._exit(code)
        theirs.close()
        ours.settimeout(LAUNCH_TIMEOUT)
        self.pid, self._sock = pid, ours
        # Any other child of this process (a job Dash forks here after all) must not hold our end
        # open: the launcher would not see its worker go.
        os.register_at_fork(after_in_child=self._forget)
        return pid

    def _forget(self) -> None:
        if os.getpid() != self._owner and self._sock is not None:
            self._sock.close()
            self._sock = None

    def launch(self, name: str, args: tuple, kwargs: dict) -> int:
        """Have the launcher fork the job ``name(*args, **kwargs)``; the job's pid.

        Raises
        ------
        Unsendable
            the arguments do not pickle (nothing was sent).
        LauncherGone
            the launcher is not running, or did not answer within
            :data:`LAUNCH_TIMEOUT`; it is not used again.
        LaunchFailed
            the launcher could not fork this job.
        """
        try:
            payload = pickle.dumps((name, args, kwargs), protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as exc:  # any object's __reduce__ may raise anything
            raise Unsendable(f"{type(exc).__name__}: {exc}") from exc
        answer = self._ask(payload)
        pid = int(answer.decode())
        if pid < 0:
            raise LaunchFailed("the job launcher could not fork")
        return pid

    def _ask(self, payload: bytes) -> bytes:
        """Send one message and read its answer; LauncherGone (and the launcher closed) if none comes."""
        with self._lock:
            if self._sock is None:
                raise LauncherGone("no launcher")
            try:
                _send(self._sock, payload)
                answer = _receive(self._sock)
                reason = "it closed its end"
            except OSError as exc:  # socket.timeout included
                answer, reason = None, f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
            if answer is None:
                self.close()
                raise LauncherGone(f"the job launcher is gone ({reason})")
            return answer

    def jobs(self) -> list[int]:
        """The pids of the jobs the launcher forked that are still running (not its spare)."""
        import psutil

        if self.pid is None:
            return []
        try:
            spare = int(self._ask(b"").decode())
        except LauncherGone:
            spare = -1
        try:
            kids = psutil.Process(self.pid).children()
        except psutil.Error:
            return []
        running = []
        for kid in kids:
            try:
                if kid.pid != spare and kid.status() != psutil.STATUS_ZOMBIE:
                    running.append(kid.pid)
            except psutil.Error:  # ended meanwhile
                pass
        return running

    def close(self) -> None:
        """Close the worker's end: the launcher exits (its jobs run on)."""
        sock, self._sock = self._sock, None
        if sock is not None:
            sock.close()

    # --- in the launcher ---------------------------------------------------------------------------

    def _serve(self, sock: socket.socket) -> None:
        signal.set_wakeup_fd(-1)  # the worker's: a signal here must not wake the worker's loop
        signal.signal(signal.SIGCHLD, signal.SIG_IGN)  # the kernel reaps the jobs
        for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGQUIT, signal.SIGHUP, signal.SIGUSR1,
                    signal.SIGUSR2, signal.SIGWINCH, signal.SIGABRT):
            signal.signal(sig, signal.SIG_DFL)  # not the worker's handlers: those are gunicorn's
        launcher = os.getpid()
        spare: tuple[int, int] | None = None
        while True:
            if spare is None:  # forked while nobody waits: a job starts at once
                spare = self._fork_spare(sock, launcher)
            message = _receive(sock)
            if message is None:  # the worker is gone
                if spare is not None:
                    os.close(spare[1])  # the spare reads the end, and exits
                return
            if not message:  # a question: which child is the spare
                _send(sock, str(spare[0] if spare is not None else -1).encode())
                continue
            pid = -1
            if spare is not None:
                pid, fd = spare
                spare = None
                try:
                    _write_all(fd, message)
                except OSError:  # the spare is gone (killed by someone): fork one now
                    pid = -1
                finally:
                    os.close(fd)
            if pid < 0:
                pid = self._fork_job(sock, message, launcher)
            _send(sock, str(pid).encode())

    def _fork_spare(self, sock: socket.socket, launcher: int) -> tuple[int, int] | None:
        """A forked process that waits for its job on a pipe: ``(pid, the pipe's write end)``."""
        read, write = os.pipe()
        try:
            pid = os.fork()
        except OSError:
            os.close(read)
            os.close(write)
            return None
        if pid == 0:
            os.close(write)
            sock.close()
            self._lower()
            message = _read_all(read)
            if not message:
                os._exit(0)  # no job came: the launcher is closing
            self._run(message, launcher)
        os.close(read)
        return pid, write

    def _fork_job(self, sock: socket.socket, message: bytes, launcher: int) -> int:
        """Fork the job of ``message`` directly; its pid, or -1 if the fork failed."""
        try:
            pid = os.fork()
        except OSError:
            return -1
        if pid == 0:
            sock.close()
            self._lower()
            self._run(message, launcher)
        return pid

    def _lower(self) -> None:
        try:
            if os.getpriority(os.PRIO_PROCESS, 0) < self.nice:
                os.setpriority(os.PRIO_PROCESS, 0, self.nice)
        except OSError:
            pass

    def _run(self, message: bytes, launcher: int) -> None:
        """In a job forked by the launcher: run it, and exit."""
        signal.signal(signal.SIGCHLD, signal.SIG_DFL)  # a job may wait for processes of its own
        code = 0
        args: tuple = ()
        try:
            if self.on_fork is not None:
                self.on_fork(launcher)
            name, args, kwargs = pickle.loads(message)
            job = self.lookup(name)
        except BaseException:  # the job never ran: say so where its result is looked for
            code = 1
            text = traceback.format_exc()
            sys.stderr.write(text)
            if self.on_lost is not None:
                try:
                    self.on_lost(args, text)
                except BaseException:
                    traceback.print_exc(file=sys.stderr)
        else:
            try:
                job(*args, **kwargs)
            except BaseException:  # a job's failure is its own: say so, and exit
                code = 1
                traceback.print_exc(file=sys.stderr)
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)
