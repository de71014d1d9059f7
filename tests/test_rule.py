"""What every workflow script does (spotcal.rule.call): the stage called with the rule's keywords in
the job's own Python, logging to the rule's log, OpenCV on the job's threads, and a stage's exit
status (spotcal.problems.guard) the job's."""

from __future__ import annotations

import logging
import os
import subprocess
import sys
from pathlib import Path

import cv2
import pytest

from spotcal.problems import EXIT_BAD_INPUT
from spotcal.rule import call

STAGES = """
import cv2
from pathlib import Path

from spotcal.core.errors import SessionError
from spotcal.problems import guard

def opencv_threads(out):
    Path(out).write_text(str(cv2.getNumThreads()))

def blas_threads(out):
    import ctypes
    import numpy  # the stage's numpy, loaded after the job set BLAS's threads

    libraries = sorted((Path(numpy.__file__).parents[1] / "numpy.libs").glob("libscipy_openblas64_*.so"))
    threads = ctypes.CDLL(str(libraries[0])).scipy_openblas_get_num_threads64_() if libraries else "unknown"
    Path(out).write_text(str(threads))

def bad_input(problems):
    with guard("detect", problems):
        raise SessionError(Path(problems).parent / "poses.csv", "no poses", 2)
"""


@pytest.fixture
def job(tmp_path, monkeypatch):
    """A job's folder, its stages importable, and a root logger of its own (the job's log)."""
    (tmp_path / "stages_under_test.py").write_text(STAGES)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(logging.getLogger(), "handlers", [])
    yield tmp_path
    for handler in logging.getLogger().handlers:
        handler.close()


def test_a_stage_gets_threads_only_where_it_takes_them(job):
    call("spotcal.core.io:write_text", {"path": "a.txt", "text": "x", "threads": 2}, "call.log")
    assert (job / "a.txt").read_text() == "x"


def test_a_job_in_its_own_python_logs_to_its_log_and_exits_with_its_stages_status(job):
    src = str(Path(__file__).resolve().parents[1] / "src")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, str(job)])}

    def job_run(stage: str, keywords: dict) -> subprocess.CompletedProcess:
        code = f"from spotcal.rule import call; call({stage!r}, {keywords!r}, 'job.log')"
        return subprocess.run([sys.executable, "-c", code], cwd=job, env=env, capture_output=True, text=True)

    done = job_run("spotcal.core.io:write_text", {"path": "a.txt", "text": "x", "threads": 1})
    assert done.returncode == 0 and "write_text done" in (job / "job.log").read_text()
    bad = job_run("stages_under_test:bad_input", {"problems": "problems.csv"})
    assert bad.returncode == EXIT_BAD_INPUT and "Traceback" not in bad.stderr
    assert "no poses" in (job / "problems.csv").read_text()


def test_blas_is_on_one_thread_whatever_the_jobs_threads(job):
    """Snakemake sets BLAS's threads to the job's; the job's threads are its stage's to share out."""
    src = str(Path(__file__).resolve().parents[1] / "src")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, str(job)]), "OPENBLAS_NUM_THREADS": "2"}
    code = (
        "from spotcal.rule import call; call('stages_under_test:blas_threads', {'out': 'n.txt', 'threads': 2}, 'j.log')"
    )
    subprocess.run([sys.executable, "-c", code], cwd=job, env=env, check=True)
    if (job / "n.txt").read_text() == "unknown":
        pytest.skip("numpy's BLAS is not the bundled OpenBLAS: its threads cannot be asked")
    assert (job / "n.txt").read_text() == "1"


def test_opencv_uses_the_jobs_threads(job):
    """A one-thread job's OpenCV on one thread: its own threads took cores Snakemake gave other jobs
    (detection cost 7.7 ms of CPU a frame on two threads, 4.5 ms on one)."""
    before = cv2.getNumThreads()
    try:
        for threads in (1, 3):
            call("stages_under_test:opencv_threads", {"out": "n.txt", "threads": threads}, "call.log")
            assert (job / "n.txt").read_text() == str(threads)
    finally:
        cv2.setNumThreads(before)


def test_bad_input_ends_the_job_with_the_guards_exit_status(job, capsys):
    with pytest.raises(SystemExit) as stop:
        call("stages_under_test:bad_input", {"problems": "problems.csv", "threads": 1}, "call.log")
    assert stop.value.code == EXIT_BAD_INPUT
    assert "no poses" in (job / "problems.csv").read_text()
    assert "bad input: " in capsys.readouterr().err
