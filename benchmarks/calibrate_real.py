"""The calibrate stage of the real sessions (../shared/real, as benchmarks/real.py builds them) in
one process, on 1 and on 2 cores (`spotcal.core.parallel`: the job's ``threads``), beside the bare
OpenCV/scipy baseline (`real_speed.calibrate_baseline`: PnP, Shah, plain LSQ and its LOO refits,
on BLAS's own threads) run in the same rounds, alternating, so that the shared machine's load
hits all alike (issue 26: the calibrate job ≤ 1.0x the baseline's wall time).

The sessions' detect and intrinsics stages run once first (not timed). Each round calibrates
every session afresh, its figures included, as the workflow's calibrate job does; the job's own
imports (~1.3 s on a quiet machine) and Snakemake's start are not in these numbers, which
benchmarks/real.py's table has. Printed: the best of ``repeats`` rounds (lowest wall: the least
disturbed) of wall and CPU seconds, CPU counting the forked workers, and the ratios over the
baseline; with ``--profile`` the stage's own cProfile on one core, by CPU time.

    .venv/bin/python benchmarks/calibrate_real.py [--real ../shared/real] [--repeats 2] [--profile]
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
from detect_real import real_folder
from real import BUILDERS, absent, make_sessions
from real_speed import calibrate_baseline

from spotcal.calibrate.stage import calibrate
from spotcal.core.parallel import cores
from spotcal.detect.stage import detect
from spotcal.intrinsics.stage import estimate_intrinsics
from spotcal.paths import rule_files
from spotcal.session.load import load_session

UPSTREAM = ("points.csv", "frames.csv", "camera.json")


def cpu_seconds() -> float:
    """CPU of this process and of its finished children (the forked workers)."""
    return sum(
        usage.ru_utime + usage.ru_stime
        for usage in (resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN))
    )


def timed(function, **keywords) -> tuple[float, float]:
    wall, cpu = time.perf_counter(), cpu_seconds()
    function(**keywords)
    return time.perf_counter() - wall, cpu_seconds() - cpu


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


def rounds(work: Path, repeats: int) -> pd.DataFrame:
    rows = []
    for name in BUILDERS:
        raw, done = work / "raw" / name, work / "upstream" / name
        session = load_session(raw)
        for _ in range(repeats):
            rows.append({"session": name, "run": "baseline", **_seconds(calibrate_baseline(session, done))})
            for count in (1, 2):
                files = calibrate_files(raw, done, work / "results" / name)
                with cores(count):
                    seconds = timed(calibrate, **files)
                rows.append({"session": name, "run": f"calibrate, {count} core(s)", **_seconds(seconds)})
    return pd.DataFrame(rows)


def _seconds(pair) -> dict:
    return {"wall s": pair[0], "CPU s": pair[1]}


def table(measured: pd.DataFrame) -> pd.DataFrame:
    """The best round (lowest wall) of each run, with its ratios over the session's baseline."""
    best = measured.loc[measured.groupby(["session", "run"], sort=False)["wall s"].idxmin()].reset_index(drop=True)
    baseline = best[best["run"] == "baseline"].set_index("session")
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
    args = parser.parse_args()
    if absent(args.real):
        return 2
    with tempfile.TemporaryDirectory(prefix="spotcal-calibrate-real-") as tmp:
        work = Path(tmp)
        make_sessions(args.real, work)
        for name in BUILDERS:
            upstream(work / "raw" / name, work / "upstream" / name)
        if args.profile:
            profile(work)
        best = table(rounds(work, args.repeats))
    print(f"\nthe calibrate stage in process, best of {args.repeats} alternating rounds (lowest wall)")
    print(best.to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
