"""The calibrate job of the real sessions (../shared/real, as benchmarks/real.py builds them) on 1
and on 2 threads, beside the bare OpenCV/scipy baseline (`real_speed.calibrate_baseline`: PnP,
Shah, plain LSQ and its LOO refits, in this process on BLAS's own threads), in alternating rounds
so that the shared machine's load hits all alike (issue 26: the calibrate job ≤ 1.0x the
baseline's wall time).

The sessions' detect and intrinsics stages run once first (not timed). Each round calibrates
every session afresh as the workflow's job does, its figures included: a fresh Python running
`spotcal.rule.call` with the job's ``threads`` (its imports in the time; Snakemake's own start,
~0.1 s, not). Printed: the best of ``repeats`` rounds (lowest wall: the least disturbed) of wall
and CPU seconds (the job's CPU with its forked workers') and the ratios over the baseline. Each
round also times 4 pieces of 0.5 s of pure CPU on 1 and 2 forked workers (`fork_map`): what
the host gave two workers at that moment (a shared host gives a niced process less than its cores).
With ``--profile`` first the stage's own cProfile on one core in this process, by CPU time (with
OPENBLAS_NUM_THREADS=1 in the environment, BLAS on one thread as in the job; the baseline then too).

    .venv/bin/python benchmarks/calibrate_real.py [--real ../shared/real] [--repeats 2] [--profile] [--keep DIR]
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
from detect_real import real_folder
from real import BUILDERS, absent, make_sessions
from real_speed import calibrate_baseline

from spotcal.calibrate.stage import calibrate
from spotcal.core.parallel import cores, fork_map
from spotcal.detect.stage import detect
from spotcal.intrinsics.stage import estimate_intrinsics
from spotcal.paths import rule_files
from spotcal.session.load import load_session

UPSTREAM = ("points.csv", "frames.csv", "camera.json")


def children_cpu() -> float:
    """CPU seconds of this process's finished children (a job, and the workers it forked)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def job(files: dict, threads: int, log: Path) -> tuple[float, float]:
    """(wall, CPU) of the calibrate job on ``threads`` in a fresh Python, as a rule's script runs it,
    with the BLAS threads Snakemake's environment gives it."""
    keywords = {k: [str(p) for p in v] if isinstance(v, list) else str(v) for k, v in files.items()}
    keywords["threads"] = threads
    code = f"from spotcal.rule import call; call('spotcal.calibrate.stage:calibrate', {keywords!r}, {str(log)!r})"
    env = {**os.environ, **dict.fromkeys(("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"), str(threads))}
    wall, cpu = time.perf_counter(), children_cpu()
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
    return time.perf_counter() - wall, children_cpu() - cpu


def upstream(raw: Path, results: Path) -> None:
    """detect and intrinsics of one session, as the workflow runs them before calibrate."""
    detect(**rule_files("detect", raw, results))
    estimate_intrinsics(**rule_files("intrinsics", raw, results))


def calibrate_files(raw: Path, upstream_results: Path, results: Path) -> dict:
    """The calibrate stage's keywords for a fresh results folder holding only its inputs."""
    shutil.rmtree(results, ignore_errors=True)
    results.mkdir(parents=True)
    for name in UPSTREAM:
        shutil.copy(upstream_results / name, results / name)
    return {**rule_files("calibrate", raw, results), "camera": [results / "camera.json"]}


def busy(seconds: float) -> None:
    start = time.process_time()
    while time.process_time() - start < seconds:
        pass


def host_check() -> list[dict]:
    """Wall seconds of 4 pieces of 0.5 s of CPU on 1 and on 2 forked workers."""
    rows = []
    for count in (1, 2):
        with cores(count):
            wall = time.perf_counter()
            fork_map(busy, [0.5] * 4)
        rows.append(
            {"session": "(host)", "run": f"4 x 0.5 s of CPU, {count} worker(s)", "wall s": time.perf_counter() - wall}
        )
    return rows


def rounds(work: Path, repeats: int) -> pd.DataFrame:
    rows, sessions = [], {name: load_session(work / "raw" / name) for name in BUILDERS}
    for _ in range(repeats):
        rows += host_check()
        for name, session in sessions.items():
            done = work / "upstream" / name
            rows.append({"session": name, "run": "baseline", **_seconds(calibrate_baseline(session, done))})
            for threads in (1, 2):
                files = calibrate_files(work / "raw" / name, done, work / "results" / name)
                seconds = job(files, threads, work / f"{name}.calibrate.log")
                rows.append({"session": name, "run": f"calibrate job, {threads} thread(s)", **_seconds(seconds)})
    return pd.DataFrame(rows)


def _seconds(pair) -> dict:
    return {"wall s": pair[0], "CPU s": pair[1]}


def table(measured: pd.DataFrame) -> pd.DataFrame:
    """The best round (lowest wall) of each run, with its ratios over the session's baseline."""
    best = measured.loc[measured.groupby(["session", "run"], sort=False)["wall s"].idxmin()].reset_index(drop=True)
    baseline = best[best["run"] == "baseline"].set_index("session")  # none for the host check
    best["wall ratio"] = best["wall s"] / best["session"].map(baseline["wall s"])
    best["CPU ratio"] = best["CPU s"] / best["session"].map(baseline["CPU s"])
    return best


def profile(work: Path) -> None:
    for name in BUILDERS:
        files = calibrate_files(work / "raw" / name, work / "upstream" / name, work / "results" / name)
        profiler = cProfile.Profile(time.process_time)
        profiler.runcall(calibrate, **files)
        print(f"\n{name}: the calibrate stage on one core, cProfile by CPU time")
        pstats.Stats(profiler, stream=sys.stdout).sort_stats("cumulative").print_stats(40)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--real", type=Path, default=real_folder(), help="default: ../shared/real above the checkout")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--profile", action="store_true", help="and print the stage's profile on one core")
    parser.add_argument("--keep", type=Path, help="make the sessions and results here (kept, and reused)")
    args = parser.parse_args()
    if absent(args.real):
        return 2
    with tempfile.TemporaryDirectory(prefix="spotcal-calibrate-real-") as tmp:
        work = args.keep or Path(tmp)
        make_sessions(args.real, work)
        for name in BUILDERS:
            if not (work / "upstream" / name / "camera.json").is_file():
                upstream(work / "raw" / name, work / "upstream" / name)
        if args.profile:
            profile(work)
        best = table(rounds(work, args.repeats))
    print(f"\nthe calibrate job, best of {args.repeats} alternating rounds (lowest wall)")
    print(best.to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
