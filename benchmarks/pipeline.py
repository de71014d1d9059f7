"""Time the pipeline as `make report` runs it: a fresh run on empty raw/results folders, then a
second run with nothing changed. Goals (issue 6): fresh ≤ 180 s on 2 cores, rerun ≤ 10 s.

    .venv/bin/python benchmarks/pipeline.py [--cores 2] [--keep DIR]

Prints both times, their ratios to the goals, and where the fresh run spent its time (wall per
rule, summed from the rules' benchmark files), and its CPU time, so that a run on a busy machine still
shows what the pipeline itself costs: the CPU seconds of the fresh run over the cores are its floor
on an idle machine.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
GOALS_S = {"fresh": 180.0, "rerun": 10.0}


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run(work: Path, cores: int) -> tuple[float, float, str]:
    """Wall seconds, CPU seconds (snakemake and every job it ran) and the log of one run."""
    config = [f"raw_dir={work / 'raw'}", f"results_dir={work / 'results'}", f"logs_dir={work / 'logs'}"]
    start, cpu_before = time.perf_counter(), _children_cpu_s()
    done = subprocess.run(
        [SNAKEMAKE, "--cores", str(cores), "--config", *config], cwd=ROOT, capture_output=True, text=True
    )
    elapsed, cpu = time.perf_counter() - start, _children_cpu_s() - cpu_before
    if done.returncode != 0:
        sys.exit(f"snakemake failed ({done.returncode}):\n{done.stderr[-3000:]}")
    return elapsed, cpu, done.stdout + done.stderr


def time_per_rule(logs: Path) -> pd.DataFrame:
    """Wall seconds per rule from the jobs' benchmark files (their sampled cpu_time misses short jobs)."""
    rows = [
        (p.name.removesuffix(".benchmark.tsv"), pd.read_csv(p, sep="\t")["s"].iloc[0])
        for p in logs.rglob("*.benchmark.tsv")
    ]
    table = pd.DataFrame(rows, columns=["rule", "wall_s"])
    return table.groupby("rule")["wall_s"].agg(["count", "sum", "max"]).sort_values("sum", ascending=False)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--keep", type=Path, help="work in this folder (kept) instead of a temporary one")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="spotcal-bench-") as tmp:
        work = args.keep or Path(tmp)
        fresh_s, fresh_cpu_s, _ = run(work, args.cores)
        rerun_s, _, log = run(work, args.cores)
        reports = sorted(p.parent.name for p in (work / "results").glob("*/report.html"))
        print(f"sessions reported: {len(reports)} ({', '.join(reports)})")
        print(
            f"fresh run: {fresh_s:7.1f} s on {args.cores} cores; goal {GOALS_S['fresh']:.0f} s; "
            f"ratio {fresh_s / GOALS_S['fresh']:.2f}"
        )
        print(
            f"rerun:     {rerun_s:7.1f} s; goal {GOALS_S['rerun']:.0f} s; ratio {rerun_s / GOALS_S['rerun']:.2f}; "
            f"{'did no work' if 'Nothing to be done' in log else 'DID WORK'}"
        )
        print(f"fresh / rerun: {fresh_s / rerun_s:.0f}x")
        floor_s = fresh_cpu_s / args.cores
        print(
            f"fresh run CPU: {fresh_cpu_s:.0f} s; / {args.cores} cores = {floor_s:.0f} s, its floor on idle "
            f"cores; ratio to the goal {floor_s / GOALS_S['fresh']:.2f}"
        )
        if fresh_s > 1.5 * floor_s:
            print(f"  wall is {fresh_s / floor_s:.1f}x the floor: the cores were shared with other work")
        print("\nper rule in the fresh run (s; jobs overlap on the cores):")
        print(time_per_rule(work / "logs").round(1).to_string())
    return 0


if __name__ == "__main__":
    sys.exit(main())
