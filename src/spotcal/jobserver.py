"""Warm starts for the workflow's jobs: one process per run imports the libraries once, and each job
is a fork of it instead of a fresh Python that imports them again.

A job's libraries (numpy, pandas, OpenCV, Pinocchio, matplotlib, scipy, papermill) cost 0.7-1.6 s
of CPU to import, more than most jobs' work; a session runs eight jobs. The Snakefile's ``onstart``
starts the server (`start`), which sets ``SPOTCAL_JOB_SERVER`` for the jobs; `spotcal.rule.run`
hands its stage call to the server (`submit`) and runs it itself when there is none, or it cannot be
reached (a cluster node, another Python), so the server changes how fast a job starts, never what
it does.

Per job the server forks a monitor, which receives the job (its stage, keywords, working folder,
environment and its stdin/stdout/stderr), forks the worker that calls the stage, and sends back how
it ended. The worker is in the job's place: its output goes to the job's files, its exit code is the
job's, and it dies with the job (a job killed by Snakemake or by a signal ends its worker first).

    python -m spotcal.jobserver SOCKET_FOLDER SCRIPTS_FOLDER PARENT_PID   (what `start` runs)
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import importlib.util
import inspect
import json
import logging
import os
import pkgutil
import re
import select
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

ENV = "SPOTCAL_JOB_SERVER"  # "<server pid>:<socket path>"
SOCKET = "jobs.sock"
# imported before the server takes jobs: what every job that reads a session needs
BASE = ("numpy", "pandas", "cv2", "yaml", "pinocchio", "spotcal.session.load", "spotcal.core.tables")
# imported between jobs once it takes them: what some jobs import when they start
LATER = ("matplotlib.pyplot", "scipy.optimize")
# then run once ("module:function"): what a job's session check, first figure or report page would
# load or compile
WARM_UPS = ("spotcal.session.load:warm_up", "spotcal.core.figures:warm_up", "spotcal.report.render:warm_up")
STAGE = re.compile(r"""run\(\s*["'](spotcal\.[\w.]+):(\w+)["']""")  # a workflow script's (module, stage)
# the server's log line of one job (written by `_monitor`, read by benchmarks/pipeline.py)
JOB_LINE = re.compile(
    r"^(?P<stage>\S+) (?P<log>\S+): exit (?P<exit>-?\d+), (?P<wall>[\d.]+) s wall, (?P<cpu>[\d.]+) s CPU, "
    r"from (?P<start>[\d.]+) s$",
    re.M,
)
STOPS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)  # what stops a job
SERVER_START = time.perf_counter()  # the jobs' start times in the server's log count from here
WAIT_S = 30.0  # how long a job waits for a server that is still importing its first libraries
# one thread for the linear algebra of every job, as Snakemake gives a one-thread job
ONE_THREAD = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "GOTO_NUM_THREADS")


# ---- the job's side ---------------------------------------------------------------------------


def call(stage: str, keywords: dict, log: str) -> None:
    """``stage`` ("module:function") called with ``keywords`` (``threads`` only where it takes them,
    and as OpenCV's), logging to ``log``: what a job does, in its own Python or in a fork here."""
    logging.basicConfig(filename=log, filemode="w", level=logging.INFO, format="%(asctime)s %(name)s: %(message)s")
    function = _named(stage)
    if "cv2" in sys.modules:  # OpenCV's own threads take the cores Snakemake gave other jobs
        sys.modules["cv2"].setNumThreads(keywords.get("threads", 1))
    if "threads" not in inspect.signature(function).parameters:
        keywords = {k: v for k, v in keywords.items() if k != "threads"}
    result = function(**keywords)
    logging.info("%s done: %s", function.__name__, result if isinstance(result, (str, list)) else type(result).__name__)


def _named(name: str):
    """The function a "module:function" name names, its module imported."""
    module, _, function = name.partition(":")
    return getattr(importlib.import_module(module), function)


def submit(stage: str, keywords: dict, log: str) -> int | None:
    """Run ``stage`` ("module:function") with ``keywords`` on the run's server and return the job's
    exit code; None when there is no server to take it (the caller runs it itself)."""
    if not os.environ.get(ENV):
        return None
    job = {"stage": stage, "keywords": keywords, "log": log, "cwd": os.getcwd(), "env": dict(os.environ)}
    # a job started in the background ignores SIGINT (a shell's `&`): so does its fork
    job.update(
        argv=sys.argv, prefix=sys.prefix, ignored=[s.name for s in STOPS if signal.getsignal(s) == signal.SIG_IGN]
    )
    try:
        data = json.dumps(job, default=_path_text).encode()
    except TypeError:  # a keyword JSON cannot carry: the job runs here
        return None
    conn = _connect()
    if conn is None:
        return None
    with conn:
        try:
            socket.send_fds(conn, [struct.pack("!Q", len(data)) + data], [0, 1, 2])
        except OSError:  # the server went away: its monitor cannot have started the job
            return None
        reply = _wait(conn)
    return None if "refused" in reply else int(reply["exit"])


def _path_text(value) -> str:
    """Paths as text (a stage takes either); anything else JSON cannot carry is refused."""
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    raise TypeError(type(value).__name__)


def _connect() -> socket.socket | None:
    pid, _, path = os.environ.get(ENV, "").partition(":")
    if not path:
        return None
    deadline = time.monotonic() + WAIT_S
    # a server that has ended removed its folder (it may linger as a zombie until the run reaps it)
    while not os.path.exists(path) and os.path.isdir(os.path.dirname(path)) and _alive(int(pid)):
        if time.monotonic() > deadline:
            return None
        time.sleep(0.01)
    conn = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        conn.connect(path)
    except OSError:
        conn.close()
        return None
    return conn


def _alive(pid: int) -> bool:
    """Running: a server that failed to start stays a zombie until the run reaps it at its end."""
    try:
        os.kill(pid, 0)
        state = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0]
    except FileNotFoundError:  # no /proc (not Linux): kill's answer is all there is
        return True
    except OSError:
        return False
    return state != "Z"


class _Stopped(Exception):
    pass


def _wait(conn: socket.socket) -> dict:
    """How the worker ended ({"exit": code}, or {"refused": why} for a job it will not run); a signal
    to this job ends the worker first (the monitor kills it when the job's end of the connection
    closes) and then this job with 128 + the signal's number."""
    stopped = []

    def stop(signum, _frame):
        stopped.append(signum)
        raise _Stopped

    for signum in STOPS:
        if signal.getsignal(signum) != signal.SIG_IGN:
            signal.signal(signum, stop)
    try:
        reply = _read_all(conn)
    except _Stopped:
        conn.shutdown(socket.SHUT_WR)
        conn.settimeout(10)
        try:
            _read_all(conn)
        except (OSError, _Stopped):
            pass
        return {"exit": 128 + stopped[0]}
    if not reply:  # the server went away mid-job (killed with the run)
        print("spotcal.jobserver: the job server ended before the job", file=sys.stderr)
        return {"exit": 1}
    return json.loads(reply)


def _read_all(conn: socket.socket) -> bytes:
    chunks = []
    while chunk := conn.recv(65536):
        chunks.append(chunk)
    return b"".join(chunks)


# ---- the run's side ---------------------------------------------------------------------------


def start(scripts: Path, log) -> subprocess.Popen:
    """The server of this run, its log in ``log``; sets ``SPOTCAL_JOB_SERVER`` for the jobs that
    this process starts from now on. It takes jobs once it has imported `BASE`; until then a job waits."""
    folder = tempfile.mkdtemp(prefix="spotcal-jobs-")  # mode 0700: only this user can connect
    env = {**os.environ, **dict.fromkeys(ONE_THREAD, "1")}
    with open(log, "w") as err:
        server = subprocess.Popen(
            [sys.executable, "-m", "spotcal.jobserver", folder, str(scripts), str(os.getpid())],
            stdin=subprocess.DEVNULL,
            stdout=err,
            stderr=err,
            env=env,
        )
    os.environ[ENV] = f"{server.pid}:{Path(folder) / SOCKET}"
    return server


def stop(server: subprocess.Popen) -> None:
    """End the server (after the run's last job) and wait for it, so that its jobs' CPU time is
    counted as this process's children's."""
    os.environ.pop(ENV, None)
    server.terminate()
    server.wait()


def serve(folder: Path, scripts: Path, parent: int) -> None:
    """Import `BASE`, take jobs on ``folder/SOCKET``, import the rest between jobs; end on SIGTERM or
    when the run that started it (process ``parent``) is gone."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C stops the run's jobs; the run then stops this
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    for name in BASE:
        _warm(functools.partial(importlib.import_module, name))
    later = [functools.partial(importlib.import_module, m) for m in (*LATER, *_stages(scripts))]
    later += [functools.partial(lambda name: _named(name)(), name) for name in WARM_UPS]
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        # bound and listening before it appears: a job that sees the path can connect
        listener.bind(str(folder / f".{SOCKET}"))
        listener.listen(64)
        os.rename(folder / f".{SOCKET}", folder / SOCKET)
        while os.getppid() == parent:
            _reap()
            if _waiting(listener, 0 if later else 0.5):
                _fork_monitor(listener)
            elif later:
                _warm(later.pop(0))
    finally:
        listener.close()
        for name in (SOCKET, f".{SOCKET}"):
            (folder / name).unlink(missing_ok=True)
        folder.rmdir()
        _reap(block=True)
        sys.stderr.flush()
        os._exit(0)  # the run waits for this: not for the teardown of every library it imported


def _stages(scripts: Path) -> list[str]:
    """Every module of the packages whose stages the workflow's scripts call (not their command
    lines): a stage imports its figures, renderer or solver only where it needs them."""
    stages = sorted({m for f in scripts.glob("*.py") for m, _ in STAGE.findall(f.read_text())})
    packages = [p for p in sorted({m.rpartition(".")[0] for m in stages}) if importlib.util.find_spec(p)]
    paths = {p: importlib.import_module(p).__path__ for p in packages}
    inside = [f"{p}.{m.name}" for p in packages for m in pkgutil.iter_modules(paths[p]) if m.name != "cli"]
    return [*stages, *sorted(set(inside) - set(stages))]


def _warm(step) -> None:
    """One step of warming up; one that fails leaves that work to the jobs (which say why)."""
    try:
        step()
    except Exception as exc:
        print(f"spotcal.jobserver: not warmed up: {step}: {exc!r}", file=sys.stderr, flush=True)


def _waiting(listener: socket.socket, timeout: float) -> bool:
    return bool(select.select([listener], [], [], timeout)[0])


def _reap(block: bool = False) -> None:
    """Wait for ended monitors (so their CPU time counts as the server's children's)."""
    while True:
        try:
            pid, _ = os.waitpid(-1, 0 if block else os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return


def _fork_monitor(listener: socket.socket) -> None:
    conn, _ = listener.accept()
    sys.stdout.flush()
    sys.stderr.flush()
    if os.fork() == 0:
        listener.close()
        code = 1
        try:
            code = _monitor(conn)
        finally:
            os._exit(code)
    conn.close()


def _monitor(conn: socket.socket) -> int:
    """Take one job from ``conn``, run it in a worker and send how it ended; kill the worker when the
    job's end closes first."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    uid = struct.unpack("3i", conn.getsockopt(socket.SOL_SOCKET, socket.SO_PEERCRED, struct.calcsize("3i")))[1]
    if uid != os.getuid():
        return 1  # another user's: it sees a closed connection
    job, fds = _receive(conn)
    if job.get("prefix") != sys.prefix:  # another Python's (a conda environment's): it runs there
        conn.sendall(json.dumps({"refused": f"not {sys.prefix}'s job"}).encode())
        return 0
    started = time.perf_counter()
    pid = os.fork()
    if pid == 0:
        conn.close()
        _work(job, fds)
    for fd in fds:
        os.close(fd)
    code, usage = _watch(conn, pid)
    with contextlib.suppress(OSError):  # the job is gone already
        conn.sendall(json.dumps({"exit": code}).encode())
    conn.close()
    # where the time went per job: Snakemake's benchmark files measure only the job's own process
    cpu_s = usage.ru_utime + usage.ru_stime
    wall_s = time.perf_counter() - started
    since_s = started - SERVER_START
    print(
        f"{job['stage']} {job['log']}: exit {code}, {wall_s:.2f} s wall, {cpu_s:.2f} s CPU, from {since_s:.2f} s",
        file=sys.stderr,
    )
    return 0


def _receive(conn: socket.socket) -> tuple[dict, list[int]]:
    data, fds, _, _ = socket.recv_fds(conn, 65536, 3)
    size = struct.unpack("!Q", data[:8])[0]
    data = data[8:]
    while len(data) < size:
        data += conn.recv(size - len(data))
    return json.loads(data), fds


def _watch(conn: socket.socket, pid: int):
    """The worker's exit code (negative: the signal that ended it) and its resource usage."""
    ended = [os.pidfd_open(pid)] if hasattr(os, "pidfd_open") else []
    while True:
        ready = select.select([conn, *ended], [], [], None if ended else 0.02)[0]
        done, status, usage = os.wait4(pid, os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status), usage
        if conn in ready:  # the job was stopped or killed: so is its worker
            os.kill(pid, signal.SIGTERM)
            _, status, usage = os.wait4(pid, 0)
            return os.waitstatus_to_exitcode(status), usage


def _work(job: dict, fds: list[int]) -> None:
    """In the job's place: its folder, environment, standard streams and signals; never returns."""
    for target, fd in enumerate(fds):
        os.dup2(fd, target)
        os.close(fd)
    os.chdir(job["cwd"])
    os.environ.clear()
    os.environ.update(job["env"])
    sys.argv = job["argv"]
    for signum in STOPS:  # as a fresh Python started by the job would have them
        default = signal.default_int_handler if signum == signal.SIGINT else signal.SIG_DFL
        signal.signal(signum, signal.SIG_IGN if signum.name in job["ignored"] else default)
    signal.signal(signal.SIGCHLD, signal.SIG_DFL)
    _fresh_random()
    code = 0
    try:
        call(job["stage"], job["keywords"], job["log"])
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except BaseException:  # as a fresh Python would: the traceback on stderr, exit code 1
        traceback.print_exc()
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def _fresh_random() -> None:
    """Unseeded generators seeded anew, as in a fresh process, not the server's state in every job."""
    import random

    random.seed()
    if "numpy" in sys.modules:
        sys.modules["numpy"].random.seed()


if __name__ == "__main__":
    serve(Path(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3]))
