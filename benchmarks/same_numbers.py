"""Do two versions of spotcal give the same numbers? Runs the pipeline of an earlier commit and of
this checkout on the same raw sessions, then compares every session's frames.csv,
pose_positions.csv and calibration.json (and, for information, the other CSV and JSON results).

    .venv/bin/python benchmarks/same_numbers.py --base HEAD~1 [--work DIR] [--tolerance 1e-9]

The base commit is checked out with ``git worktree`` into the work folder and runs with its own
``src/`` first on the path; it renders the demo sessions (simulate=true), which this checkout
then analyses as captured ones (simulate=false), so both read the same bytes. Numbers are compared
as numbers (absolute difference), text exactly. Prints one row per file and the largest difference
of each; exits 1 when a contract file differs by more than the tolerance.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
CONTRACT = ("frames.csv", "pose_positions.csv", "calibration.json")


def run_pipeline(checkout: Path, raw: Path, results: Path, logs: Path, simulate: bool) -> None:
    config = [
        f"raw_dir={raw}",
        f"results_dir={results}",
        f"logs_dir={logs}",
        f"simulate={str(simulate).lower()}",
        "plan={study: false}",
    ]
    env = {**os.environ, "PYTHONPATH": str(checkout / "src")}
    demo = checkout / "config" / "demo.yaml"  # the simulated sessions, since issue 16 (before: config.yaml's)
    layered = ["--configfile", str(demo)] if demo.is_file() else []
    command = [SNAKEMAKE, "--cores", "2", *layered, "--config", *config]
    done = subprocess.run(command, cwd=checkout, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"snakemake in {checkout} failed ({done.returncode}):\n{done.stderr[-3000:]}")


def _leaves(value, path=""):
    """(path, leaf) of every number or string in a JSON document."""
    if isinstance(value, dict):
        for key in sorted(value):
            yield from _leaves(value[key], f"{path}/{key}")
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from _leaves(item, f"{path}[{i}]")
    else:
        yield path, value


def _difference(a, b) -> float:
    """|a − b| for numbers (0 for two NaN/None), inf for text or shapes that differ."""
    if isinstance(a, bool) or isinstance(b, bool) or not all(isinstance(v, (int, float)) or v is None for v in (a, b)):
        return 0.0 if a == b else math.inf
    if a is None or b is None:
        return 0.0 if a is b else math.inf
    if math.isnan(a) and math.isnan(b):
        return 0.0
    return abs(a - b)


def _text(path: Path, root: Path) -> str:
    """A result file's text with its results folder written as <results> (captions name paths)."""
    return path.read_text().replace(str(root), "<results>")


def compare_json(a: Path, b: Path, roots: tuple[Path, Path]) -> tuple[float, str]:
    left, right = (dict(_leaves(json.loads(_text(p, r)))) for p, r in zip((a, b), roots))
    if set(left) != set(right):
        return math.inf, f"keys differ: {sorted(set(left) ^ set(right))[:3]}"
    worst = max(left, key=lambda k: _difference(left[k], right[k]), default="")
    return (_difference(left[worst], right[worst]) if worst else 0.0), worst


def compare_csv(a: Path, b: Path, roots: tuple[Path, Path]) -> tuple[float, str]:
    left, right = (pd.read_csv(io.StringIO(_text(p, r))) for p, r in zip((a, b), roots))
    if list(left.columns) != list(right.columns) or len(left) != len(right):
        return math.inf, "columns or rows differ"
    worst, where = 0.0, ""
    for column in left.columns:
        x, y = left[column], right[column]
        if pd.api.types.is_numeric_dtype(x) and pd.api.types.is_numeric_dtype(y):
            both_nan = x.isna() & y.isna()
            if (x.isna() != y.isna()).any():
                return math.inf, f"{column}: empty in one"
            diff = float((x - y).abs()[~both_nan].max()) if (~both_nan).any() else 0.0
        else:
            diff = 0.0 if x.fillna("").astype(str).equals(y.fillna("").astype(str)) else math.inf
        if diff > worst:
            worst, where = diff, column
    return worst, where


def compare(base: Path, new: Path) -> pd.DataFrame:
    rows = []
    for session in sorted(p.name for p in base.iterdir() if p.is_dir() and (new / p.name).is_dir()):
        for path in sorted((base / session).glob("*")):
            if path.suffix not in (".csv", ".json") or path.name == "problems.csv":
                continue
            other = new / session / path.name
            if not other.is_file():
                rows.append([session, path.name, math.inf, "missing in the new run"])
                continue
            diff, where = (compare_json if path.suffix == ".json" else compare_csv)(path, other, (base, new))
            rows.append([session, path.name, diff, where])
    return pd.DataFrame(rows, columns=["session", "file", "max_abs_difference", "where"])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--base", required=True, help="the earlier commit (any git revision)")
    parser.add_argument("--work", type=Path, help="work folder (kept); default a temporary one")
    parser.add_argument("--tolerance", type=float, default=1e-9)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="spotcal-same-") as tmp:
        work = args.work or Path(tmp)
        checkout = work / "base"
        if not checkout.exists():
            subprocess.run(
                ["git", "worktree", "add", "--detach", str(checkout), args.base],
                cwd=ROOT,
                check=True,
                capture_output=True,
            )
        try:
            run_pipeline(checkout, work / "raw", work / "results_base", work / "logs_base", simulate=True)
            run_pipeline(ROOT, work / "raw", work / "results_new", work / "logs_new", simulate=False)
        finally:
            if args.work is None:
                subprocess.run(["git", "worktree", "remove", "--force", str(checkout)], cwd=ROOT, capture_output=True)
        table = compare(work / "results_base", work / "results_new")
    pd.set_option("display.width", 160)
    print(table.to_string(index=False))
    contract = table[table["file"].isin(CONTRACT)]
    worst = float(contract["max_abs_difference"].max()) if len(contract) else math.inf
    print(
        f"\ncontract files ({', '.join(CONTRACT)}): largest difference {worst:.3g} "
        f"({'within' if worst <= args.tolerance else 'OVER'} the tolerance {args.tolerance:g})"
    )
    return 0 if worst <= args.tolerance else 1


if __name__ == "__main__":
    sys.exit(main())
