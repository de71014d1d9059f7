"""What each stage's work costs, its imports left out: an earlier commit against this checkout, in one run.

    .venv/bin/python benchmarks/stage_work.py --base REV [--sessions DIR] [--repeat 3] [--threads 2]

For each of benchmarks/pipeline.py's captured sessions (rendered there first: `--sessions`, default
benchmarks/out/sessions), the four-dot plate's chain of jobs (detect, calibrate with its figures
and exports, thesis_calibration) runs through its stage functions twice, once with REV's ``src/``
(`git archive`) and once with this checkout's, each version on its own upstream results. REV must
have the same rules (the one lane: 813a0de or later); the retired lane's jobs (detect_dots,
localise_dots, calibrate_camera, ...) were measured so up to 60864a1 (docs/history/workflow.md).
Every call is a fresh process that imports the stage (and matplotlib) before its clock starts, so
the times are the work alone; the two versions alternate (and which goes first), the best of
``--repeat`` is kept. Prints CPU and wall seconds per job, base then this checkout, and which of
the job's outputs differ between the two (compared as bytes).
"""

from __future__ import annotations

import argparse
import filecmp
import json
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SESSIONS = ("cap17", "cap16", "cap14")
# stage call (spotcal.paths.RULES) -> its stage module and function (calibrate and thesis_calibration: one job)
JOBS = {
    "detect": "detect:detect",
    "calibrate": "calibrate:calibrate",
    "thesis_calibration": "thesis:thesis_analysis",
}
WORKER = """
import importlib, json, sys, time
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot  # noqa: F401  figure jobs import it where they draw: not part of the work
from spotcal.paths import rule_files
job, stage_function, raw, results, threads = sys.argv[1:6]
stage_module, function = stage_function.split(":")
stage = getattr(importlib.import_module(f"spotcal.{stage_module}.stage"), function)
for extra in ("figures", "plots"):
    try:
        importlib.import_module(f"spotcal.{stage_module}.{extra}")
    except ImportError:
        pass
files = rule_files(job, raw, results)
if job == "detect":
    files["threads"] = int(threads)
wall, cpu = time.perf_counter(), time.process_time()
stage(**files)
print(json.dumps([time.perf_counter() - wall, time.process_time() - cpu]))
"""


def run_job(src: Path, job: str, raw: Path, results: Path, threads: int) -> tuple[float, float]:
    """(wall, CPU) seconds of one stage call in a fresh process with ``src`` first on the path."""
    env = {**os.environ, "PYTHONPATH": str(src)}
    args = [sys.executable, "-c", WORKER, job, JOBS[job], str(raw), str(results), str(threads)]
    done = subprocess.run(args, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{job} with {src} failed:\n{done.stderr[-3000:]}")
    return tuple(json.loads(done.stdout.splitlines()[-1]))


def snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    return {
        p.relative_to(folder).as_posix(): (p.stat().st_size, p.stat().st_mtime_ns)
        for p in folder.rglob("*")
        if p.is_file()
    }


def written(before: dict, folder: Path) -> set[str]:
    """Files of ``folder`` that are new or rewritten since ``before`` (`snapshot`)."""
    return {name for name, stamp in snapshot(folder).items() if before.get(name) != stamp}


def differing(names: set[str], a: Path, b: Path) -> list[str]:
    """Which of ``names`` differ in bytes between results folders ``a`` and ``b`` (or exist in one only)."""
    return sorted(
        n for n in names if not ((a / n).is_file() and (b / n).is_file() and filecmp.cmp(a / n, b / n, False))
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--base", required=True, help="the earlier commit (any git revision)")
    parser.add_argument("--sessions", type=Path, default=ROOT / "benchmarks" / "out" / "sessions")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--threads", type=int, default=2, help="detect's decoding threads")
    args = parser.parse_args()
    missing = [s for s in SESSIONS if not (args.sessions / s / "session.yaml").is_file()]
    if missing:
        sys.exit(f"no {', '.join(missing)} in {args.sessions}: run benchmarks/pipeline.py once to render them")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        archive = subprocess.run(["git", "archive", args.base, "src"], cwd=ROOT, capture_output=True, check=True)
        (work / "base.tar").write_bytes(archive.stdout)
        with tarfile.open(work / "base.tar") as tar:
            tar.extractall(work / "base", filter="data")
        sources = {"base": work / "base" / "src", "this": ROOT / "src"}
        for version in sources:
            for session in SESSIONS:
                (work / version / session).mkdir(parents=True)
        print(
            f"{'job':18s} {'session':8s} {'CPU s base -> this':>20s} {'wall s base -> this':>20s}  outputs that differ"
        )
        for session in SESSIONS:
            raw = args.sessions / session
            for job in JOBS:
                best, names = {}, set()
                for trial_number in range(args.repeat):
                    order = list(sources.items())  # alternated, so that neither always runs on a warmer machine
                    for version, src in order[:: 1 if trial_number % 2 == 0 else -1]:
                        trial = work / "trial" / version
                        shutil.rmtree(trial, ignore_errors=True)
                        shutil.copytree(work / version / session, trial, dirs_exist_ok=True)
                        before = snapshot(trial)
                        wall, cpu = run_job(src, job, raw, trial, args.threads)
                        names |= written(before, trial)
                        best[version] = min(best.get(version, (cpu, wall)), (cpu, wall))
                for version in sources:  # the last trial's outputs feed the next job
                    shutil.rmtree(work / version / session, ignore_errors=True)
                    shutil.copytree(work / "trial" / version, work / version / session)
                differ = differing(names, work / "base" / session, work / "this" / session)
                (b_cpu, b_wall), (t_cpu, t_wall) = best["base"], best["this"]
                print(
                    f"{job:18s} {session:8s} {b_cpu:9.2f} -> {t_cpu:5.2f}    {b_wall:9.2f} -> {t_wall:5.2f}    "
                    f"{', '.join(differ) or '-'}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
