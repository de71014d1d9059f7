"""The detect job of a real board session against OpenCV's own detector call (issue 26: within
1.3x), alternating in one run, so that the shared machine's load hits both alike.

* baseline: the frames decoded before the clock starts, then the target's detector called on each
  in turn with spotcal's flags (`spotcal.detect.boards`: ``findChessboardCornersSB`` with
  `CHESSBOARD_SEARCHES`: the thorough search, the accuracy search only where it misses; the ChArUco
  or circle-grid detector), on OpenCV's own ``threads`` threads;
* the job: the detect job as Snakemake runs its script (`JOB`): a fresh Python, the imports of
  Snakemake's script preamble, then the stage on ``threads`` threads (the rule's threads with the
  session's frames alone on the run's cores): imports, decoding, detection, numbering, tables, figures;
* in this process: `spotcal.detect.stage.detect` as the job calls it (``threads`` threads), with the
  job's figures (``stage``) and without (``tables``): the job less its start-up.

Prints wall and CPU seconds of each and the ratios, the best of ``repeats`` alternating rounds
(the lowest wall time each: the least disturbed). ``benchmarks/real.py`` prints the job against
the same baseline from its own run; by itself:

    .venv/bin/python benchmarks/detect_real.py [--real ../shared/real] [--threads 2] [--repeats 2]

Exits 1 when the detect job takes more than 1.3x the baseline's wall time.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2

ROOT = Path(__file__).resolve().parents[1]
GOAL_RATIO = 1.3


def _timed(function) -> tuple[float, float]:
    wall, cpu = time.perf_counter(), time.process_time()
    function()
    return time.perf_counter() - wall, time.process_time() - cpu


def opencv_baseline(session, threads: int):
    """A function that calls the session's detector on every frame, decoded beforehand (as 8-bit grey)."""
    from spotcal.detect.boards import find_board, read_grey

    greys = [read_grey(session.frame_path(i)) for i in range(len(session.frames))]

    def run() -> None:
        before = cv2.getNumThreads()
        cv2.setNumThreads(threads)
        try:
            for grey in greys:  # find_board: the detector call with spotcal's flags, nothing else
                find_board(grey, session.target)
        finally:
            cv2.setNumThreads(before)

    return run


# The detect job as Snakemake runs it: a fresh Python, the imports of its script preamble, then
# workflow/scripts/detect.py's call with the rule's files and the job's threads
JOB = """from snakemake.logging import logger
from snakemake.iocontainers import Snakemake
from spotcal.paths import rule_files
from spotcal.rule import call
call("spotcal.detect.stage:detect", {{**rule_files("detect", {folder!r}, {out!r}), "threads": {threads}}}, {log!r})
"""


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def fresh_job(folder: Path, out: Path, threads: int):
    """A function that runs the detect job of the session in ``folder`` in a fresh Python (`JOB`)
    and returns its (wall, CPU) seconds. Not Snakemake's benchmark file: its CPU is sampled every
    0.5 s for the first 30 samples and every 30 s after, so a job's last seconds go uncounted."""
    out.mkdir(parents=True, exist_ok=True)
    code = JOB.format(folder=str(folder), out=str(out), threads=threads, log=str(out / "detect.log"))

    def run() -> tuple[float, float]:
        wall, cpu = time.perf_counter(), _children_cpu_s()
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"the detect job failed ({done.returncode}):\n{done.stderr[-3000:]}")
        return time.perf_counter() - wall, _children_cpu_s() - cpu

    return run


def detect_ratio(folder: Path, threads: int = 2, repeats: int = 2) -> dict:
    """Wall and CPU seconds of the baseline, of the detect job under Snakemake and of spotcal's detect
    stage in this process (with and without its figures) on the session in ``folder``, the best of
    ``repeats`` alternating rounds, and the ratios."""
    import matplotlib

    matplotlib.use("Agg")
    # imported before the clock: a job's start-up is benchmarks/pipeline.py's (--startup-only)
    from spotcal.detect import figures  # noqa: F401
    from spotcal.detect.stage import detect
    from spotcal.paths import rule_files
    from spotcal.session.load import load_session

    session = load_session(folder)
    baseline = opencv_baseline(session, threads)
    best: dict[str, tuple[float, float]] = {}
    with tempfile.TemporaryDirectory(prefix="spotcal-detect-") as out:
        files = rule_files("detect", folder, Path(out) / "stage")
        runs = {
            "opencv": lambda: _timed(baseline),
            "job": fresh_job(folder, Path(out) / "job", threads),
            "stage": lambda: _timed(lambda: detect(**files, threads=threads)),
            "tables": lambda: _timed(lambda: detect(**{**files, "figures": None}, threads=threads)),
        }
        for _ in range(repeats):
            for name, run in runs.items():
                measured = run()
                best[name] = min(best.get(name, measured), measured)
    row = {"session": folder.name, "frames": len(session.frames), "threads": threads}
    for name, (wall, cpu) in best.items():
        row[f"{name}_wall_s"], row[f"{name}_cpu_s"] = wall, cpu
    return {**row, "job_ratio": row["job_wall_s"] / row["opencv_wall_s"]}


def describe(row: dict) -> str:
    def seconds(name: str) -> str:
        wall, cpu = row[f"{name}_wall_s"], row[f"{name}_cpu_s"]
        ratios = f"{wall / row['opencv_wall_s']:.2f}x, {cpu / row['opencv_cpu_s']:.2f}x CPU"
        return f"{wall:.2f} s ({cpu:.2f} s CPU) = {ratios}"

    return (
        f"{row['session']} detect ({row['frames']} frames, {row['threads']} threads): OpenCV's detector alone "
        f"{row['opencv_wall_s']:.2f} s wall ({row['opencv_cpu_s']:.2f} s CPU); the detect job (a fresh Python) "
        f"{seconds('job')} (goal <= {GOAL_RATIO}x); in this process, with its figures {seconds('stage')}, "
        f"without {seconds('tables')}"
    )


def real_folder() -> Path:
    """``shared/real`` beside the checkout or a folder above it (worktrees sit deeper)."""
    found = [parent / "shared" / "real" for parent in ROOT.parents if (parent / "shared" / "real").is_dir()]
    return found[0] if found else ROOT.parent / "shared" / "real"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--real", type=Path, default=real_folder(), help="default: ../shared/real above the checkout")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from real import kuka2_session

    source = args.real / "kuka2_eyeinhand"
    if not source.is_dir():
        print(f"skipped: kuka2_eyeinhand is not in {args.real} (the real datasets are not part of the project)")
        return 2
    with tempfile.TemporaryDirectory(prefix="spotcal-real-") as tmp:
        row = detect_ratio(kuka2_session(source, Path(tmp) / "kuka2_eyeinhand"), args.threads, args.repeats)
    print(describe(row))
    return 0 if row["job_ratio"] <= GOAL_RATIO else 1


if __name__ == "__main__":
    sys.exit(main())
