"""What `spotcal plan` (the planning a calibration job runs after its calibration) costs per session,
this checkout against an earlier commit in the same run (issue 14: <= 2 s per session), and whether
the two plan the same poses.

    .venv/bin/python benchmarks/plan_poses.py --base REV [--sessions DIR] [--results DIR] [--repeats 3]

Each session is planned in a fresh process (as the rule runs it), base and this checkout taking
turns, ``--repeats`` times each; the best wall and CPU time of each are printed (a shared machine only
ever adds time). ``--sessions``: the sessions benchmarks/pipeline.py renders (default
benchmarks/out/sessions); ``--results``: a results folder of theirs whose calibration.json and
frames.csv the plans start from (without it, the simulated lab's rig is the prior guess). The base
commit's ``src/`` is exported with ``git archive``; the plans' plan.csv are compared as numbers
(benchmarks/same_numbers.py).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
from same_numbers import compare_csv

ROOT = Path(__file__).resolve().parents[1]
GOAL_S = 2.0


def export(revision: str, folder: Path) -> Path:
    """``src/`` of ``revision`` under ``folder``."""
    archive = subprocess.run(["git", "archive", revision, "src"], cwd=ROOT, capture_output=True, check=True)
    subprocess.run(["tar", "-x", "-C", str(folder)], input=archive.stdout, check=True)
    return folder / "src"


def plan_once(src: Path, session: Path, results: Path) -> tuple[float, float]:
    """Wall and CPU seconds of one `spotcal plan` in a fresh process with ``src`` first on the path."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    command = [sys.executable, "-m", "spotcal.cli", "plan", str(session), "--results-dir", str(results)]
    done = subprocess.run(command, env={**os.environ, "PYTHONPATH": str(src)}, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"spotcal plan {session.name} with {src} failed:\n{done.stderr[-3000:]}")
    return wall, after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--base", required=True, help="the earlier commit (any git revision)")
    parser.add_argument("--sessions", type=Path, default=ROOT / "benchmarks" / "out" / "sessions")
    parser.add_argument("--results", type=Path, help="results folder with <session>/calibration.json, frames.csv")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    sessions = sorted(p for p in args.sessions.iterdir() if (p / "session.yaml").is_file())
    rows = []
    with tempfile.TemporaryDirectory(prefix="spotcal-plan-") as tmp:
        work = Path(tmp)
        sources = {"base": export(args.base, work), "new": ROOT / "src"}
        for session in sessions:
            times: dict[str, list[tuple[float, float]]] = {"base": [], "new": []}
            for name in [*sources] * args.repeats:
                results = work / name
                (results / session.name).mkdir(parents=True, exist_ok=True)
                for file in ("calibration.json", "frames.csv"):
                    if args.results and (args.results / session.name / file).is_file():
                        shutil.copy(args.results / session.name / file, results / session.name / file)
                times[name].append(plan_once(sources[name], session, results))
            plans = [work / name / session.name / "plan.csv" for name in sources]
            difference, where = compare_csv(*plans, (work / "base", work / "new"))
            for name, measured in times.items():
                wall, cpu = min(w for w, _ in measured), min(c for _, c in measured)
                compared = [difference, where] if name == "new" else [None, ""]
                rows.append([session.name, name, wall, cpu, *compared])
    table = pd.DataFrame(rows, columns=["session", "code", "wall_s", "cpu_s", "plan_max_abs_difference", "where"])
    pd.set_option("display.width", 160)
    print(f"spotcal plan per session, best of {args.repeats} (base {args.base}; goal <= {GOAL_S:g} s):")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
