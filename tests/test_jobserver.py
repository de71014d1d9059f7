"""The job server (spotcal.jobserver): a job forked from it does what the same job does in a fresh
Python: its output, exit code, folder and environment are the job's, it dies with the job, and a job
the server cannot take runs where it is."""

from __future__ import annotations

import logging
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from spotcal import jobserver
from spotcal.jobserver import call

JOBS = """
import os, sys, time
from pathlib import Path

def echo(text, out, threads=1):
    print(text)
    print("to stderr", file=sys.stderr)
    Path(out).write_text(f"{text}|{threads}|{os.getcwd()}|{os.environ.get('SPOTCAL_TEST_MARK')}|{os.getpid()}")

def fail():
    raise ValueError("broken on purpose")

def leave(code):
    sys.exit(code)

def dispositions(out):
    import signal
    Path(out).write_text(" ".join(str(signal.getsignal(s) == signal.SIG_IGN) for s in (signal.SIGINT, signal.SIGTERM)))

def modules(out):
    Path(out).write_text(" ".join(sys.modules))

def wait(pid_file):
    Path(pid_file).write_text(str(os.getpid()))
    time.sleep(60)
"""


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """A server whose Python can import the test's jobs module; its address in the environment."""
    folder = tmp_path_factory.mktemp("jobserver")
    (folder / "jobs_under_test.py").write_text(textwrap.dedent(JOBS))
    scripts = folder / "scripts"
    scripts.mkdir()
    # a script naming a stage that cannot be imported: the server warms up the rest and still serves
    (scripts / "broken.py").write_text('run("spotcal.no_such_stage.stage:broken", snakemake)\n')
    (scripts / "detect_dots.py").write_text('run("spotcal.detect.stage:detect_dots", snakemake)\n')
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("PYTHONPATH", os.pathsep.join([str(folder), os.environ.get("PYTHONPATH", "")]))
        patch.delenv(jobserver.ENV, raising=False)
        process = jobserver.start(scripts, folder / "server.log")
        yield {"folder": folder, "process": process, "address": os.environ[jobserver.ENV]}
        jobserver.stop(process)


def test_a_job_runs_in_a_fork_with_its_own_streams_folder_and_environment(server, tmp_path, capfd, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("SPOTCAL_TEST_MARK", "the job's")
    code = jobserver.submit("jobs_under_test:echo", {"text": "hello", "out": "out.txt", "threads": 3}, "job.log")
    assert code == 0
    text, threads, cwd, mark, pid = (tmp_path / "out.txt").read_text().split("|")
    assert (text, threads, Path(cwd), mark) == ("hello", "3", tmp_path, "the job's")
    assert int(pid) != os.getpid()  # it ran in the server's fork, not here
    out, err = capfd.readouterr()
    assert "hello" in out and "to stderr" in err
    assert "echo done" in (tmp_path / "job.log").read_text()


def test_a_failing_job_fails_with_its_traceback(server, tmp_path, capfd, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert jobserver.submit("jobs_under_test:fail", {}, "job.log") == 1
    assert "ValueError: broken on purpose" in capfd.readouterr().err
    assert jobserver.submit("jobs_under_test:leave", {"code": 3}, "job.log") == 3


def test_the_server_logs_each_jobs_time(server, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    jobserver.submit("jobs_under_test:leave", {"code": 0}, "timed.log")
    time.sleep(0.2)  # the monitor writes its line after it has answered
    log = (server["folder"] / "server.log").read_text()
    line = [x for x in log.splitlines() if "timed.log" in x]
    assert line and "exit 0" in line[0] and "s CPU" in line[0]


def test_the_server_imports_the_stages_packages_and_says_what_it_could_not(server, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    deadline = time.monotonic() + 60  # the imports after the first jobs, between jobs
    while "spotcal.detect.figures" not in _modules(tmp_path) and time.monotonic() < deadline:
        time.sleep(0.5)
    assert {"spotcal.detect.stage", "spotcal.detect.figures", "matplotlib.pyplot"} <= _modules(tmp_path)
    assert "not warmed up" in (server["folder"] / "server.log").read_text()


def _modules(folder: Path) -> set[str]:
    """The modules a job forked now finds imported."""
    jobserver.submit("jobs_under_test:modules", {"out": "modules.txt"}, "job.log")
    return set((folder / "modules.txt").read_text().split())


def test_a_job_the_server_cannot_take_runs_here(server, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert jobserver.submit("jobs_under_test:echo", {"text": object(), "out": "x"}, "job.log") is None
    monkeypatch.setattr(sys, "prefix", str(tmp_path))  # a job in another Python (a conda environment)
    assert jobserver.submit("jobs_under_test:echo", {"text": "x", "out": "x"}, "job.log") is None
    assert not (tmp_path / "x").exists()


def test_without_a_server_the_job_runs_here(tmp_path, monkeypatch):
    monkeypatch.delenv(jobserver.ENV, raising=False)
    assert jobserver.submit("jobs_under_test:leave", {"code": 0}, "job.log") is None
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    monkeypatch.setenv(jobserver.ENV, f"{dead.stdout.strip()}:{tmp_path / 'none.sock'}")
    started = time.monotonic()
    assert jobserver.submit("jobs_under_test:leave", {"code": 0}, "job.log") is None
    assert time.monotonic() - started < 5  # a server that is gone is not waited for
    # nor one that has ended but not been reaped yet (alive to kill(pid, 0)): its folder is gone
    monkeypatch.setenv(jobserver.ENV, f"{os.getpid()}:{tmp_path / 'removed' / 'jobs.sock'}")
    started = time.monotonic()
    assert jobserver.submit("jobs_under_test:leave", {"code": 0}, "job.log") is None
    assert time.monotonic() - started < 5


def test_a_stopped_job_stops_its_worker(server, tmp_path):
    pid_file = tmp_path / "worker.pid"
    client = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys; from spotcal.jobserver import submit; "
            f"sys.exit(submit('jobs_under_test:wait', {{'pid_file': {str(pid_file)!r}}}, 'job.log'))",
        ],
        cwd=tmp_path,
        env={**os.environ, jobserver.ENV: server["address"]},
    )
    deadline = time.monotonic() + 30
    while not pid_file.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    worker = int(pid_file.read_text())
    client.send_signal(signal.SIGTERM)
    assert client.wait(timeout=15) == 128 + signal.SIGTERM
    assert _ended(worker)  # before the job reported its end


@pytest.mark.parametrize("ignored", [False, True])
def test_a_job_that_ignores_interrupts_has_a_worker_that_does(server, tmp_path, ignored):
    """A shell's background job ignores SIGINT; its fork must too, or a Ctrl-C meant for others stops it."""
    # set either way: a test run started in the background inherits SIGINT ignored
    disposition = "signal.SIG_IGN" if ignored else "signal.default_int_handler"
    ignore = f"signal.signal(signal.SIGINT, {disposition}); "
    code = (
        f"import signal, sys; {ignore}from spotcal.jobserver import submit; "
        f"sys.exit(submit('jobs_under_test:dispositions', {{'out': 'signals.txt'}}, 'job.log'))"
    )
    env = {**os.environ, jobserver.ENV: server["address"]}
    subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, check=True)
    assert (tmp_path / "signals.txt").read_text() == f"{ignored} False"


def test_the_server_ends_with_its_run_and_leaves_no_socket(tmp_path):
    run = subprocess.run(
        [
            sys.executable,
            "-c",
            "import os; from pathlib import Path; from spotcal import jobserver; "
            f"s = jobserver.start(Path({str(tmp_path)!r}), Path({str(tmp_path / 'log')!r})); "
            "print(s.pid, os.environ[jobserver.ENV])",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    pid, address = run.stdout.split()
    socket_folder = Path(address.partition(":")[2]).parent
    deadline = time.monotonic() + 30
    while (socket_folder.exists() or not _ended(int(pid))) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not socket_folder.exists()
    assert _ended(int(pid))


def _ended(pid: int) -> bool:
    """Gone, or a zombie whose parent has not reaped it yet."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0] == "Z"
    except FileNotFoundError:
        return True


def test_a_stage_gets_threads_only_where_it_takes_them(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(logging.getLogger(), "handlers", [])  # the job's log, not this session's
    call("spotcal.core.io:write_text", {"path": "a.txt", "text": "x", "threads": 2}, "call.log")
    assert (tmp_path / "a.txt").read_text() == "x"


def test_opencv_uses_the_jobs_threads(tmp_path, monkeypatch):
    """A one-thread job's OpenCV on one thread: its own threads took cores Snakemake gave other jobs
    (detection cost 7.7 ms of CPU a frame on two threads, 4.5 ms on one)."""
    import cv2

    (tmp_path / "threads_under_test.py").write_text(
        "import cv2\nfrom pathlib import Path\n\n"
        "def opencv_threads(out):\n    Path(out).write_text(str(cv2.getNumThreads()))\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(logging.getLogger(), "handlers", [])
    before = cv2.getNumThreads()
    try:
        for threads in (1, 3):
            call("threads_under_test:opencv_threads", {"out": "n.txt", "threads": threads}, "call.log")
            assert (tmp_path / "n.txt").read_text() == str(threads)
    finally:
        cv2.setNumThreads(before)


def test_a_server_that_failed_to_start_is_not_waited_for(tmp_path, monkeypatch):
    """Its folder is there, its socket never comes, and it lingers as a zombie until the run ends."""
    zombie = subprocess.Popen([sys.executable, "-c", "pass"])
    deadline = time.monotonic() + 10
    while not _ended(zombie.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    (tmp_path / "folder").mkdir()
    monkeypatch.setenv(jobserver.ENV, f"{zombie.pid}:{tmp_path / 'folder' / 'jobs.sock'}")
    started = time.monotonic()
    assert jobserver.submit("jobs_under_test:leave", {"code": 0}, "job.log") is None
    assert time.monotonic() - started < 5
    zombie.wait()
