"""Load and fault test: many users on gunicorn, one worker killed mid-run.

Starts ``gunicorn app:server`` (2 workers, loopback, a fresh result cache),
then runs N simulated users at once.  Each user opens the page through
Dash's own protocol (``/_dash-layout``, ``/_dash-dependencies``, the initial
callbacks) and makes M slider changes on ``/_dash-update-component``, each
followed through its whole callback chain as the browser would: a mix of
values other users also pick (cache hits), values of its own (misses) and
forged invalid values (answered with the validation message).  Halfway
through, one worker is killed with SIGKILL.

Reports requests, errors (by kind), the latency of a whole slider change
(median, p95), and the server's peak memory (master + workers, RSS).

``--think MEAN`` is a lecture hall instead of a stampede: every user waits an
exponentially distributed time (mean ``MEAN`` s) before each change, moves
sliders of its own -- each change keeps the user's earlier ones, so the
parameter sets accumulate and are mostly cache misses -- and has its own
views on screen (the time response and phase portrait, the frequency
response, the lift-off map and speeds, or several).  A change is timed to
the last answer of its callback chain; the background jobs it starts (the
frequency view's steady-state fill, the bifurcation diagram) are polled at
their own interval while the user thinks and reported apart (start to
result), and the user's next change ends those still running, as the page
does.  Offered load is
``users / MEAN`` changes/s; the report adds the changes/s served and the p95
per change, and the CPU time per change of the server and of the simulated
clients (which share this machine's cores with the server; a lecture hall's
browsers do not).  ``--ramp`` repeats that for several think times on one server
to find where p95 crosses 1 s (the saturation point).

Usage::

    python benchmarks/load.py [--users 50] [--changes 40] [--workers 2] [--no-kill]
    python benchmarks/load.py --think 2 --users 60 --changes 40          # the class of 60
    python benchmarks/load.py --think 2 --users 60 --changes 40 --watch-stalls   # py-spy dumps of a stall
    python benchmarks/load.py --ramp 8 4 3 2.5 2 --users 60 --changes 20 --no-kill
    python benchmarks/load.py --ramp 20 10 5 --users 20 --changes 6 --views time,phase --no-kill
"""

from __future__ import annotations

import argparse
import atexit
import os
import random
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import psutil

ROOT = Path(__file__).resolve().parents[1]

from halfcar.ui.protocol import DashSession, http_transport  # noqa: E402

SHARED = {"y0": [0.01, 0.05, 0.1], "omega": [8.0, 20.0, 30.0], "k": [10000.0, 20000.0], "m": [420.0, 500.0]}
INVALID = ["abc", float("nan"), -1.0, 1e300, None]
#: Think-time mode: the sliders a student moves and their ranges (inside the dashboard's limits).
RANGES = {"y0": (0.005, 0.15), "omega": (2.0, 90.0), "k": (5000.0, 40000.0), "m": (300.0, 600.0),
          "c": (500.0, 3000.0), "kR": (1000.0, 50000.0), "p": (0.3, 0.5)}
#: Think-time mode: the views on a user's screen, with how many users have them.
SCREENS = ((["time", "phase"], 0.4), (["freq"], 0.25), (["time", "freq"], 0.15), (["liftoff", "speed"], 0.1),
           (["bifurcation", "freq"], 0.1))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(workers: int, log: Path | None = None) -> tuple[subprocess.Popen, str, float]:
    port = free_port()
    stores = Path(tempfile.mkdtemp(prefix="halfcar-load-"))  # a fresh result cache and job store...
    atexit.register(shutil.rmtree, stores, ignore_errors=True)  # ...removed at exit (~0.5 GB a run)
    env = dict(
        os.environ,
        HALFCAR_BIND=f"127.0.0.1:{port}",
        WEB_CONCURRENCY=str(workers),
        HALFCAR_CACHE_DIR=str(stores / "results"),
        HALFCAR_JOBS_DIR=str(stores / "jobs"),
    )
    env.pop("HALFCAR_REDIS_URL", None)
    gunicorn = Path(sys.executable).with_name("gunicorn")
    start = time.monotonic()
    out = open(log, "w") if log is not None else subprocess.DEVNULL  # open as long as the server runs
    proc = subprocess.Popen([str(gunicorn), "app:server"], cwd=ROOT, env=env, stdout=out,
                            stderr=subprocess.STDOUT)
    base = f"http://127.0.0.1:{port}"
    send = http_transport(base, timeout=5.0)
    while True:
        try:
            if send("GET", "/", None)[0] == 200:
                break
        except (urllib.error.URLError, ConnectionError, TimeoutError, OSError):
            pass
        if time.monotonic() - start > 120:
            raise SystemExit("server did not start")
        time.sleep(0.05)
    return proc, base, time.monotonic() - start


class Stats:
    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.requests = 0
        self.errors_valid = 0
        self.lost_in_flight = 0
        self.invalid_answered = 0
        self.invalid_unanswered = 0
        self.change_seconds: list[float] = []
        self.by_screen: dict[str, list[float]] = {}  # the same, by the views on the user's screen
        self.changes_done = 0
        # background jobs (the frequency view's fill, the diagram): start to result, by callback output
        self.job_seconds: dict[str, list[float]] = {}
        self.jobs_replaced = 0  # ended by the user's next change before their result came
        self.errors_jobs = 0
        self.client_cpu = 0.0  # CPU seconds of the simulated clients' changes (their own threads)

    def add(self, **kw) -> None:
        with self.lock:
            for key, value in kw.items():
                if key == "change_seconds":
                    screen, seconds = value
                    self.change_seconds.append(seconds)
                    self.by_screen.setdefault(screen, []).append(seconds)
                    self.changes_done += 1
                elif key == "job":
                    output, seconds = value
                    self.job_seconds.setdefault(output, []).append(seconds)
                else:
                    setattr(self, key, getattr(self, key) + value)


def user(base: str, changes: int, seed: int, stats: Stats, kill_at: threading.Event) -> None:
    rng = random.Random(seed)
    session = DashSession(http_transport(base, timeout=60.0))
    for attempt in range(3):
        try:
            session.load()
            break
        except (urllib.error.URLError, ConnectionError, OSError, AssertionError):
            stats.add(lost_in_flight=1)
            time.sleep(0.2 * (attempt + 1))
    else:
        return
    stats.add(requests=len(session.calls))
    for i in range(changes):
        control = rng.choice(list(SHARED))
        kind = rng.random()
        try:
            if kind < 0.1:  # forged invalid value at the raw endpoint
                results = session.forge(control, "value", rng.choice(INVALID))
                stats.add(requests=len(results))
                ok = all(r.status in (200, 204) for r in results) and any(
                    "params-store" in str(r.body) for r in results
                )
                stats.add(invalid_answered=int(ok), invalid_unanswered=int(not ok))
                continue
            if kind < 0.6:
                value = rng.choice(SHARED[control])
            else:  # a value of this user's own: a cache miss
                lo, hi = min(SHARED[control]), max(SHARED[control])
                value = round(lo + (hi - lo) * rng.random(), 6)
            start = time.perf_counter()
            results = session.set(control, "value", value)
            elapsed = time.perf_counter() - start
            bad = [r for r in results if r.status not in (200, 204)]
            stats.add(requests=len(results), errors_valid=len(bad))
            if not bad:
                stats.add(change_seconds=("the default views", elapsed))
        except (urllib.error.URLError, ConnectionError, OSError):
            # the worker serving this request was killed: lost in flight
            stats.add(lost_in_flight=1)
        if i == changes // 2:
            kill_at.set()


def think_and_poll(session: DashSession, seconds: float, stats: Stats, counted: list[int]) -> None:
    """Think ``seconds``, meanwhile polling the page's background jobs at their own interval (as the page)."""
    end = time.perf_counter() + seconds
    while (left := end - time.perf_counter()) > 0:
        if not session.jobs:
            time.sleep(left)
            break
        interval = min(j.dep.get("background", {}).get("interval", 500) for j in session.jobs.values())
        time.sleep(min(interval / 1e3, left))
        try:
            results = session.poll()
        except (urllib.error.URLError, ConnectionError, OSError):
            stats.add(lost_in_flight=1)
            continue
        stats.add(requests=len(results), errors_jobs=sum(r.status not in (200, 204) for r in results))
    for job in session.history[counted[0]:]:  # the jobs that ended: with their result, or replaced
        if job.done is None and not job.replaced:
            break
        counted[0] += 1
        if job.done is not None:
            stats.add(job=(job.dep["output"], job.done - job.started))
        else:
            stats.add(jobs_replaced=1)


def thinking_user(base: str, changes: int, seed: int, stats: Stats, kill_at: threading.Event,
                  think: float, total: int, screens: tuple = SCREENS) -> None:
    """A student: think (exponential, mean ``think`` s), move one slider of its own, look at its views.

    A change is timed to the last answer of its callback chain; the background jobs it starts (the
    frequency view's fill, the diagram) are polled while the student thinks, and the next change
    ends those still running, as the page does.
    """
    rng = random.Random(seed)
    session = DashSession(http_transport(base, timeout=60.0))
    time.sleep(rng.uniform(0.0, think))  # a class does not arrive in the same millisecond
    for attempt in range(3):
        try:
            session.load()
            break
        except (urllib.error.URLError, ConnectionError, OSError, AssertionError):
            stats.add(lost_in_flight=1)
            time.sleep(0.2 * (attempt + 1))
    else:
        return
    choices, weights = zip(*screens, strict=True)
    views = rng.choices(choices, weights)[0]
    session.show(views)
    stats.add(requests=len(session.calls))
    counted = [0]
    for _ in range(changes):
        think_and_poll(session, rng.expovariate(1.0 / think), stats, counted)
        control = rng.choice(list(RANGES))
        if rng.random() < 0.1:
            value = rng.choice(SHARED.get(control, [RANGES[control][0]]))
        else:  # a value of this user's own, on top of its earlier changes: a cache miss
            lo, hi = RANGES[control]
            value = float(f"{lo + (hi - lo) * rng.random():.4g}")
        start, cpu_start = time.perf_counter(), time.thread_time()
        try:
            results = session.set(control, "value", value)
        except (urllib.error.URLError, ConnectionError, OSError):
            stats.add(lost_in_flight=1)  # the worker serving it was killed
            continue
        elapsed = time.perf_counter() - start
        bad = [r for r in results if r.status not in (200, 204)]
        stats.add(requests=len(results), errors_valid=len(bad), client_cpu=time.thread_time() - cpu_start)
        if not bad:
            stats.add(change_seconds=("+".join(views), elapsed))
        if stats.changes_done >= total // 2:
            kill_at.set()


class CpuMeter:
    """CPU seconds (user + system) spent by the server: master and workers, killed ones included.

    Sampled every 0.1 s: a worker's last sample before it was killed still counts.
    """

    def __init__(self, master: psutil.Process) -> None:
        self.master = master
        self.seen: dict[int, float] = {}
        self.jobs: set[int] = set()  # the workers' own children: background jobs
        self.stop = threading.Event()
        threading.Thread(target=self._sample, daemon=True).start()

    def _sample(self) -> None:
        while not self.stop.wait(0.1):
            self.server()

    def server(self) -> float:
        try:
            workers = self.master.children()
            procs = [self.master, *self.master.children(recursive=True)]
        except psutil.Error:
            workers, procs = [], []
        self.jobs.update(p.pid for p in procs if p != self.master and p not in workers)
        for proc in procs:
            try:
                times = proc.cpu_times()
                self.seen[proc.pid] = times.user + times.system
            except psutil.Error:
                pass
        return sum(self.seen.values())

    def jobs_cpu(self) -> float:
        """The part of :meth:`server` spent in background jobs (the workers' children) [s]."""
        self.server()
        return sum(t for pid, t in self.seen.items() if pid in self.jobs)


def watch_stalls(master: psutil.Process, out: Path, stop: threading.Event, quiet_s: float = 8.0) -> None:
    """Dump the stacks (py-spy) of a worker whose CPU time stands still for ``quiet_s`` s, and of its jobs.

    Under a class's load a worker is never idle that long: it is stuck (a lock, a wait), and the
    dump in ``out`` says where.  Needs ``py-spy`` next to this Python and the right to trace.
    """
    spy = Path(sys.executable).with_name("py-spy")
    if not spy.exists():
        print(f"  --watch-stalls: no {spy} (pip install -r requirements-dev.txt); not watching", flush=True)
        return
    last: dict[int, tuple[float, float]] = {}
    dumped: set[int] = set()
    while not stop.wait(1.0):
        try:
            workers = master.children()
        except psutil.Error:
            continue
        for w in workers:
            try:
                cpu = sum(w.cpu_times()[:2])
            except psutil.Error:
                continue
            now = time.monotonic()
            seen = last.get(w.pid)
            if seen is None or cpu != seen[0]:
                last[w.pid] = (cpu, now)
                continue
            if now - seen[1] < quiet_s or w.pid in dumped:
                continue
            dumped.add(w.pid)
            try:
                jobs = [(j.pid, j.status(), j.nice()) for j in w.children(recursive=True)]
            except psutil.Error:
                jobs = []
            with out.open("a") as f:
                f.write(f"=== {time.ctime()}: worker {w.pid} without CPU for {now - seen[1]:.0f} s; "
                        f"its jobs (pid, status, niceness): {jobs}\n")
                for pid in [w.pid, *(j[0] for j in jobs[:4])]:
                    f.write(subprocess.run([str(spy), "dump", "--pid", str(pid)], capture_output=True,
                                           text=True).stdout + "\n")
            print(f"  a worker stalled: stacks in {out}", flush=True)


def _p(lat: list[float], q: float) -> float:
    return lat[min(len(lat) - 1, int(q * (len(lat) - 1) + 0.5))] if lat else float("nan")


def run_phase(base: str, users: int, changes: int, think: float, kill_at: threading.Event,
              seed0: int = 0, screens: tuple = SCREENS) -> tuple[Stats, float]:
    stats = Stats()
    start = time.perf_counter()
    with ThreadPoolExecutor(users) as pool:
        for seed in range(users):
            pool.submit(thinking_user, base, changes, seed0 + seed, stats, kill_at, think, users * changes,
                        screens)
    return stats, time.perf_counter() - start


def think_main(args: argparse.Namespace) -> None:
    log = Path(tempfile.mkdtemp(prefix="halfcar-load-log-")) / "gunicorn.log"
    proc, base, startup = start_server(args.workers, log)
    master = psutil.Process(proc.pid)
    kill_at, killed, stop = threading.Event(), [], threading.Event()

    def killer() -> None:
        while not stop.is_set():
            if kill_at.wait(0.05) and not killed and not args.no_kill:
                victim = master.children()[0]
                killed.append(victim.pid)
                os.kill(victim.pid, signal.SIGKILL)
                return

    threading.Thread(target=killer, daemon=True).start()
    if args.watch_stalls:
        threading.Thread(target=watch_stalls, args=(master, log.with_name("stalls.txt"), stop),
                         daemon=True).start()
    cpu = CpuMeter(master)
    thinks = args.ramp or [args.think]
    rows = []
    try:
        print(f"server start to first page: {startup:.2f} s; {args.workers} workers; server log {log}")
        for i, think in enumerate(thinks):
            phase_kill = kill_at if i == len(thinks) - 1 else threading.Event()
            screens = ((args.views.split(","), 1.0),) if args.views else SCREENS
            server0, jobs0 = cpu.server(), cpu.jobs_cpu()
            stats, wall = run_phase(base, args.users, args.changes, think, phase_kill, 1000 * i, screens)
            server_cpu = cpu.server() - server0
            jobs_cpu = cpu.jobs_cpu() - jobs0
            lat = sorted(stats.change_seconds)
            rows.append((think, args.users / think, len(lat) / wall, _p(lat, 0.5), _p(lat, 0.95),
                         lat[-1] if lat else float("nan"), stats))
            print(f"think {think:g} s: offered {args.users / think:.1f} changes/s, served "
                  f"{len(lat) / wall:.1f} changes/s; per change median {_p(lat, 0.5) * 1e3:.0f} ms, "
                  f"p95 {_p(lat, 0.95) * 1e3:.0f} ms, max {lat[-1] * 1e3:.0f} ms over {len(lat)} changes; "
                  f"errors {stats.errors_valid}; lost in flight {stats.lost_in_flight}", flush=True)
            for screen, seconds in sorted(stats.by_screen.items()):
                ls = sorted(seconds)
                print(f"  views {screen}: {len(ls)} changes, median {_p(ls, 0.5) * 1e3:.0f} ms, "
                      f"p95 {_p(ls, 0.95) * 1e3:.0f} ms", flush=True)
            for output, seconds in sorted(stats.job_seconds.items()):
                js = sorted(seconds)
                output = output.strip(".").split("...")[0].split("@")[0]  # its first output
                print(f"  background {output}: {len(js)} jobs with a result, start to result median "
                      f"{_p(js, 0.5) * 1e3:.0f} ms, p95 {_p(js, 0.95) * 1e3:.0f} ms", flush=True)
            print(f"  background jobs ended by the user's next change: {stats.jobs_replaced}; "
                  f"job polls that failed: {stats.errors_jobs}", flush=True)
            if lat:
                per = server_cpu / len(lat)
                print(f"  CPU per change: server {per * 1e3:.0f} ms (its share of the page loads included; "
                      f"{jobs_cpu / len(lat) * 1e3:.0f} ms of it in background jobs), "
                      f"these simulated clients {stats.client_cpu / len(lat) * 1e3:.0f} ms; "
                      f"with the clients on other machines the "
                      f"{os.cpu_count()} cores here would serve at most {os.cpu_count() / per:.0f} changes/s",
                      flush=True)
    finally:
        stop.set()
        cpu.stop.set()
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
    text = log.read_text()
    print(f"worker killed: {killed or 'none'}; server log lines at ERROR: "
          f"{sum('[ERROR]' in line for line in text.splitlines())}; tracebacks: {text.count('Traceback')}")
    crossing = [r for r in rows if r[4] > 1.0]
    if len(rows) > 1:
        below = [r for r in rows if r[4] <= 1.0]
        if crossing and below:
            print(f"saturation: p95 crosses 1 s between {max(r[2] for r in below):.1f} and "
                  f"{min(r[2] for r in crossing):.1f} changes/s served")
        else:
            print("saturation: not bracketed by these think times")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--users", type=int, default=50)
    parser.add_argument("--changes", type=int, default=40)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-kill", action="store_true")
    parser.add_argument("--watch-stalls", action="store_true",
                        help="think mode: dump the stacks (py-spy) of a worker that gets no CPU for 8 s")
    parser.add_argument("--think", type=float, help="mean think time before each change [s] (lecture hall)")
    parser.add_argument("--ramp", type=float, nargs="+", metavar="THINK",
                        help="several think times in a row on one server (the last one with the kill)")
    parser.add_argument("--views", help="think mode: every user has these views on screen, e.g. time,phase "
                                        "(default: the mix of SCREENS)")
    args = parser.parse_args()
    if args.think or args.ramp:
        think_main(args)
        return

    proc, base, startup = start_server(args.workers)
    master = psutil.Process(proc.pid)
    peak = 0
    stop = threading.Event()
    kill_at = threading.Event()
    killed = []

    def sample_memory() -> None:
        nonlocal peak
        while not stop.is_set():
            try:
                procs = [master, *master.children(recursive=True)]
                peak = max(peak, sum(p.memory_info().rss for p in procs))
            except psutil.Error:
                pass
            if kill_at.is_set() and not killed and not args.no_kill:
                victim = master.children()[0]
                killed.append(victim.pid)
                os.kill(victim.pid, signal.SIGKILL)
            time.sleep(0.05)

    sampler = threading.Thread(target=sample_memory, daemon=True)
    sampler.start()
    stats = Stats()
    start = time.perf_counter()
    try:
        with ThreadPoolExecutor(args.users) as pool:
            for seed in range(args.users):
                pool.submit(user, base, args.changes, seed, stats, kill_at)
        wall = time.perf_counter() - start
        # the cache stayed consistent: a repeated parameter set is still served
        check = DashSession(http_transport(base))
        check.load()
        after = [r.status for r in check.set("y0", "value", 0.1)]
    finally:
        stop.set()
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)

    lat = sorted(stats.change_seconds)
    p95 = lat[int(0.95 * (len(lat) - 1))] if lat else float("nan")
    print(f"server start to first page: {startup:.2f} s")
    print(f"{args.users} users x {args.changes} changes, {args.workers} workers, wall {wall:.1f} s")
    print(f"requests: {stats.requests}")
    print(f"errors on valid input: {stats.errors_valid}")
    print(
        f"invalid values answered with the validation message: {stats.invalid_answered}, "
        f"not answered: {stats.invalid_unanswered}"
    )
    print(f"lost in flight (worker killed: {killed or 'none'}): {stats.lost_in_flight}")
    print(
        f"slider change, whole callback chain: median {statistics.median(lat) * 1e3:.0f} ms, "
        f"p95 {p95 * 1e3:.0f} ms, max {lat[-1] * 1e3:.0f} ms over {len(lat)} changes"
    )
    print(f"server peak memory (master + workers, RSS): {peak / 2**20:.0f} MiB")
    print(f"after the run: {after}")


if __name__ == "__main__":
    main()
