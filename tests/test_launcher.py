"""The job launcher: a process that forks the jobs, so that a server worker never forks after it starts."""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import diskcache
import psutil
import pytest

from halfcar.ui import background
from halfcar.ui import launcher as launcher_module
from halfcar.ui.background import JobManager
from halfcar.ui.launcher import Launcher, LauncherGone, Unsendable


def _wait_for(path: Path, timeout: float = 30.0) -> dict:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and path.stat().st_size:
            try:
                return json.loads(path.read_text())
            except json.JSONDecodeError:  # being written
                pass
        time.sleep(0.02)
    raise AssertionError(f"{path} not written in {timeout} s")


def _note(path: str, value: int) -> None:
    """A job: write where it ran (pid, parent, niceness) and what it was given."""
    Path(path + ".tmp").write_text(json.dumps({"pid": os.getpid(), "ppid": os.getppid(),
                                               "nice": os.getpriority(os.PRIO_PROCESS, 0),
                                               "value": value}))
    os.replace(path + ".tmp", path)


def _fail(path: str, value: int) -> None:
    raise RuntimeError("a job that fails")


def _sleep(path: str, value: int) -> None:
    time.sleep(value)


JOBS = {"note": _note, "fail": _fail, "sleep": _sleep}


def _gone(pid: int, timeout: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if psutil.Process(pid).status() == psutil.STATUS_ZOMBIE:
                return False  # nobody reaped it
        except psutil.NoSuchProcess:
            return True
        time.sleep(0.05)
    return False


@pytest.fixture
def launcher():
    seen = []
    one = Launcher(JOBS.__getitem__, nice=os.getpriority(os.PRIO_PROCESS, 0) + 3, on_fork=seen.append)
    one.start()
    yield one
    one.close()
    if one.pid is not None:
        _gone(one.pid)
        try:
            os.waitpid(one.pid, 0)
        except ChildProcessError:
            pass


def test_a_launched_job_is_the_launchers_child_at_its_niceness(launcher, tmp_path):
    out = tmp_path / "a.json"
    pid = launcher.launch("note", (str(out), 7), {})
    seen = _wait_for(out)
    assert seen["pid"] == pid and pid != os.getpid()
    assert seen["ppid"] == launcher.pid  # not forked by this process
    assert seen["nice"] == os.getpriority(os.PRIO_PROCESS, 0) + 3
    # the launcher itself keeps the worker's priority: a request never waits for a lowered fork
    assert psutil.Process(launcher.pid).nice() == os.getpriority(os.PRIO_PROCESS, 0)
    assert seen["value"] == 7
    assert _gone(pid)  # ended, and reaped by the kernel: no zombie waits for anyone


def test_a_failing_job_leaves_the_launcher_serving(launcher, tmp_path):
    failed = launcher.launch("fail", (str(tmp_path / "x"), 0), {})
    assert _gone(failed)
    out = tmp_path / "b.json"
    launcher.launch("note", (str(out), 2), {})
    assert _wait_for(out)["value"] == 2


def test_arguments_that_do_not_pickle_are_refused_before_anything_is_sent(launcher, tmp_path):
    with pytest.raises(Unsendable):
        launcher.launch("note", (lambda: 0, 1), {})
    out = tmp_path / "c.json"
    launcher.launch("note", (str(out), 3), {})  # the conversation is still in step
    assert _wait_for(out)["value"] == 3


def test_the_launcher_exits_when_its_worker_closes_and_its_jobs_run_on(launcher, tmp_path):
    job = launcher.launch("sleep", (str(tmp_path / "x"), 2), {})
    launcher.close()
    assert _gone(launcher.pid) or psutil.Process(launcher.pid).status() == psutil.STATUS_ZOMBIE
    assert psutil.Process(job).is_running()  # the running job is left to finish
    with pytest.raises(LauncherGone):
        launcher.launch("note", (str(tmp_path / "y"), 1), {})


def test_a_killed_launcher_is_reported_gone_and_not_used_again(launcher, tmp_path):
    os.kill(launcher.pid, signal.SIGKILL)
    os.waitpid(launcher.pid, 0)
    with pytest.raises(LauncherGone):
        launcher.launch("note", (str(tmp_path / "y"), 1), {})
    assert not launcher.running


def _double(x):
    return 2 * x


def test_the_job_manager_runs_dash_jobs_through_its_launcher_and_falls_back_to_its_own_fork(tmp_path,
                                                                                           monkeypatch):
    manager = JobManager(diskcache.Cache(str(tmp_path / "jobs")))
    manager.register("double", _double, progress=False)
    monkeypatch.setattr(background, "_MANAGER", manager)
    launcher_pid = background.start_launcher(nice=0)
    try:
        assert launcher_pid == manager.launcher.pid

        def run(key: str, x: int) -> tuple[int, int]:
            pid = manager.call_job_fn(key, manager.func_registry["double"], [x], {})
            deadline = time.monotonic() + 30
            while not manager.result_ready(key) and time.monotonic() < deadline:
                time.sleep(0.02)
            return pid, manager.get_result(key, pid)

        pid, result = run("k1", 21)
        assert result == 42
        assert _gone(pid)  # the launcher's child, reaped by the kernel (ours would be a zombie)
        manager.register("late", _double, progress=False)  # unknown to the launcher, a copy made before
        pid = manager.call_job_fn("k3", manager.func_registry["late"], [1], {})
        deadline = time.monotonic() + 30
        while not manager.result_ready("k3") and time.monotonic() < deadline:
            time.sleep(0.02)
        error = manager.get_result("k3", pid)["background_callback_error"]  # Dash shows it to the user
        assert "could not start" in error["msg"] and "KeyError" in error["tb"]
        os.kill(manager.launcher.pid, signal.SIGKILL)  # the launcher is gone: the worker forks itself
        os.waitpid(manager.launcher.pid, 0)
        pid, result = run("k2", 5)
        assert result == 10
        assert psutil.Process(pid).ppid() == os.getpid()
    finally:
        if manager.launcher is not None:
            manager.launcher.close()


def test_a_job_starts_in_the_spare_forked_in_advance_and_a_killed_spare_is_replaced(launcher, tmp_path):
    def spare() -> int:
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            kids = [p for p in psutil.Process(launcher.pid).children() if p.status() != psutil.STATUS_ZOMBIE]
            if kids:
                return kids[0].pid
            time.sleep(0.02)
        raise AssertionError("no spare forked")

    waiting = spare()  # forked before any job was asked for
    out = tmp_path / "d.json"
    assert launcher.launch("note", (str(out), 4), {}) == waiting
    assert _wait_for(out)["pid"] == waiting
    _gone(waiting)
    killed = spare()
    os.kill(killed, signal.SIGKILL)  # the next spare, killed by someone: the job is forked now instead
    assert _gone(killed)
    out = tmp_path / "e.json"
    pid = launcher.launch("note", (str(out), 5), {})
    nice = os.getpriority(os.PRIO_PROCESS, 0) + 3
    assert _wait_for(out) == {"pid": pid, "ppid": launcher.pid, "nice": nice, "value": 5}


def test_the_running_jobs_are_listed_without_the_spare(launcher, tmp_path):
    assert launcher.jobs() == []
    first = launcher.launch("sleep", (str(tmp_path / "x"), 30), {})
    second = launcher.launch("sleep", (str(tmp_path / "y"), 30), {})
    try:
        assert sorted(launcher.jobs()) == sorted([first, second])
    finally:
        for pid in (first, second):
            os.kill(pid, signal.SIGKILL)


def test_a_launcher_that_does_not_answer_is_given_up_within_the_timeout(launcher, tmp_path):
    os.kill(launcher.pid, signal.SIGSTOP)
    try:
        start = time.monotonic()
        with pytest.raises(LauncherGone, match="timed out"):
            launcher.launch("note", (str(tmp_path / "x"), 1), {})
        assert time.monotonic() - start < launcher_module.LAUNCH_TIMEOUT + 2.0
        assert not launcher.running
    finally:
        os.kill(launcher.pid, signal.SIGCONT)


def test_a_child_forked_by_the_worker_does_not_keep_the_launcher_alive(launcher):
    child = os.fork()
    if child == 0:  # e.g. a job Dash forked in the worker after all
        time.sleep(30)
        os._exit(0)
    try:
        launcher.close()
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:  # the launcher saw its worker's end close, though a child lives
            if psutil.Process(launcher.pid).status() == psutil.STATUS_ZOMBIE:
                break
            time.sleep(0.05)
        assert psutil.Process(launcher.pid).status() == psutil.STATUS_ZOMBIE
    finally:
        os.kill(child, signal.SIGKILL)
        os.waitpid(child, 0)


def test_a_job_that_cannot_start_is_reported_where_its_result_is_looked_for(tmp_path):
    lost = tmp_path / "lost.json"

    def on_lost(args, text):
        Path(lost).write_text(json.dumps({"args": list(args), "error": text.splitlines()[-1]}))

    one = Launcher(JOBS.__getitem__, on_lost=on_lost)
    one.start()
    try:
        one.launch("registered after the launcher started", ("key-1", 2), {})
        seen = _wait_for(lost)
        assert seen["args"] == ["key-1", 2] and "KeyError" in seen["error"]
    finally:
        one.close()
        _gone(one.pid)
        os.waitpid(one.pid, 0)
