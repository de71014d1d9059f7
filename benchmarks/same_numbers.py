"""Do two versions of spotcal give the same numbers? Runs the pipeline of an earlier commit and of
this checkout on the same raw sessions and checks what issue "One lane for every target" promised:

* the thesis analysis's tables of every four-dot session (frames.csv, positions.csv,
  pose_positions.csv, incremental.csv, tables/table1_errors.csv) equal within ``--tolerance``;
  Table 2 (tables/table2_dot_search.csv) maps the static session's points with its calibration's
  recommended camera_in_base, so it moves with that answer: it is reported apart, next to how far
  the answer moved, and once more from this checkout's thesis analysis with the base's
  calibration.json, which must then equal the base's within the tolerance;
* every four-dot calibration session's recommended true error (base: accuracy.json's
  ``methods[method]``; this checkout: calibration.json's ``accuracy.methods[method]``) no more
  than 5 % or ``--slack-mm`` above the base's, and in rotation 5 % or ``--slack-deg``;
* every other calibration session's recommended sensor pose (camera_in_base or
  camera_in_effector) within ``--pose-tolerance`` m and rad of the base's.

    .venv/bin/python benchmarks/same_numbers.py --base 60864a1 [--work DIR] [--tolerance 1e-9]

The base commit is checked out with ``git worktree`` into the work folder and runs with its own
``src/`` first on the path; it renders the demo sessions (simulate=true), which this checkout
then analyses as captured ones (simulate=false), so both read the same bytes. Reports are left
out (``--omit-from report_session``): they hold no number of their own. With ``--work`` the folder
is kept, and a second run redoes only what Snakemake finds out of date. Prints one row per check;
exits 1 when one fails.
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
import yaml

from spotcal.core.transforms import Transform
from spotcal.thesis.stage import thesis_analysis

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
THESIS_TABLES = (
    "frames.csv",
    "positions.csv",
    "pose_positions.csv",
    "incremental.csv",
    "tables/table1_errors.csv",
)
TABLE2 = "tables/table2_dot_search.csv"
SENSORS = ("camera_in_base", "camera_in_effector")
COLUMNS = ["session", "check", "base", "new", "difference", "limit", "ok"]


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
    command = [SNAKEMAKE, "--cores", "2", *layered, "--omit-from", "report_session", "--config", *config]
    done = subprocess.run(command, cwd=checkout, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"snakemake in {checkout} failed ({done.returncode}):\n{done.stderr[-3000:]}")


def _text(path: Path, root: Path) -> str:
    """A result file's text with its results folder written as <results> (captions name paths)."""
    return path.read_text().replace(str(root), "<results>")


def compare_csv(a: Path, b: Path, roots: tuple[Path, Path]) -> tuple[float, str]:
    """Largest absolute difference of two tables (NaN equal to NaN) and its column; inf where their
    columns, rows or text differ."""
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


def row(session, check, base, new, difference, limit) -> dict:
    return dict(zip(COLUMNS, [session, check, base, new, difference, limit, bool(difference <= limit)]))


def sensor_of(calibration: dict) -> Transform:
    """The recommended sensor pose of a calibration.json, either version, either setup."""
    name = next(n for n in SENSORS if n in calibration)
    child, parent = name.split("_in_")
    return Transform.from_matrix(calibration[name], child, parent)


def table_rows(session: str, base: Path, new: Path, tolerance: float) -> list[dict]:
    """The thesis tables of a four-dot session, base against new."""
    out = []
    for name in THESIS_TABLES:
        if not (base / session / name).is_file():
            continue
        if not (new / session / name).is_file():
            out.append(row(session, name, "", "missing", math.inf, tolerance))
            continue
        diff, where = compare_csv(base / session / name, new / session / name, (base, new))
        out.append(row(session, name, "", where, diff, tolerance))
    return out


def table2_rows(session: str, raw: Path, base: Path, new: Path, tolerance: float, work: Path) -> list[dict]:
    """Table 2 as each version wrote it (it moves with the named calibration's answer: reported,
    not checked), how far that answer moved, and this checkout's Table 2 from the base's answer."""
    named = yaml.safe_load((raw / session / "session.yaml").read_text())["calibration"]
    moved_m, moved_deg = sensor_of(json.loads((new / named / "calibration.json").read_text())).distance_to(
        sensor_of(json.loads((base / named / "calibration.json").read_text()))
    )
    written, where = compare_csv(base / session / TABLE2, new / session / TABLE2, (base, new))
    again = work / "table2_from_base" / session
    again.mkdir(parents=True, exist_ok=True)
    thesis_analysis(
        session_yaml=raw / session / "session.yaml",
        frames=new / session / "frames.csv",
        positions=again / "positions.csv",
        pose_positions=again / "pose_positions.csv",
        figures=again / "thesis_figures.json",
        named_calibration=[base / named / "calibration.json"],
    )
    same, where_same = compare_csv(base / session / TABLE2, again / TABLE2, (base, again.parent))
    return [
        row(
            session,
            f"{named}'s recommended camera_in_base moved (mm, deg)",
            "",
            f"{moved_deg:.4g} deg",
            moved_m * 1e3,
            math.inf,
        ),
        row(session, f"{TABLE2} as written (with {named}'s own answer)", "", where, written, math.inf),
        row(session, f"{TABLE2} from the base's {named} calibration.json", "", where_same, same, tolerance),
    ]


def accuracy_of(results: Path) -> dict | None:
    """The true errors of a four-dot calibration: calibration.json's ``accuracy``, or before the one
    lane accuracy.json."""
    if (results / "accuracy.json").is_file():
        return json.loads((results / "accuracy.json").read_text())
    return json.loads((results / "calibration.json").read_text()).get("accuracy")


def accuracy_rows(session: str, base: Path, new: Path, slack_mm: float, slack_deg: float) -> list[dict]:
    """The recommended estimate's true error, base against new."""
    before, after = accuracy_of(base / session), accuracy_of(new / session)
    if before is None and after is None:  # a session without truth
        return []
    if before is None or after is None:
        return [row(session, "true error: no accuracy in one version", "", "", math.inf, 0.0)]
    b, n = before["methods"][before["method"]], after["methods"][after["method"]]
    method = f"{before['method']} -> {after['method']}"
    out = []
    for key, slack, unit in (("translation_error_mm", slack_mm, "mm"), ("rotation_error_deg", slack_deg, "deg")):
        limit = max(0.05 * b[key], slack)
        out.append(row(session, f"true error {unit} ({method})", b[key], n[key], n[key] - b[key], limit))
    return out


def pose_rows(session: str, base: Path, new: Path, tolerance: float) -> list[dict]:
    """The recommended sensor pose of a calibration, base against new."""
    before, after = (json.loads((r / session / "calibration.json").read_text()) for r in (base, new))
    sensor = sensor_of(after)
    dt_m, da_deg = sensor.distance_to(sensor_of(before))
    method = f"{before['method']} -> {after['method']}"
    return [
        row(session, f"{sensor.name} translation m ({method})", "", "", dt_m, tolerance),
        row(session, f"{sensor.name} rotation rad ({method})", "", "", math.radians(da_deg), tolerance),
    ]


def compare(raw: Path, base: Path, new: Path, args, work: Path) -> pd.DataFrame:
    rows = []
    for session in sorted(p.name for p in base.iterdir() if p.is_dir() and (new / p.name).is_dir()):
        four_dots = (base / session / "pose_positions.csv").is_file()
        if four_dots:
            rows += table_rows(session, base, new, args.tolerance)
            if (base / session / TABLE2).is_file():
                rows += table2_rows(session, raw, base, new, args.tolerance, work)
            if (base / session / "calibration.json").is_file():
                # the four-dot answer moved with the one lane (the engine for refined_all_dots): reported, not checked
                rows += pose_rows(session, base, new, math.inf)
                rows += accuracy_rows(session, base, new, args.slack_mm, args.slack_deg)
        elif (base / session / "calibration.json").is_file():
            rows += pose_rows(session, base, new, args.pose_tolerance)
    return pd.DataFrame(rows, columns=COLUMNS)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--base", required=True, help="the earlier commit (any git revision)")
    parser.add_argument("--work", type=Path, help="work folder (kept); default a temporary one")
    parser.add_argument("--tolerance", type=float, default=1e-9, help="the thesis tables' largest difference")
    parser.add_argument("--slack-mm", type=float, default=0.02, help="true error allowed above the base's, mm")
    parser.add_argument(
        "--slack-deg", type=float, default=0.001, help="the same in rotation, deg (0.02 mm at the lab's 1.1 m)"
    )
    parser.add_argument("--pose-tolerance", type=float, default=1e-6, help="board sessions' answers, m and rad")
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
        table = compare(work / "raw", work / "results_base", work / "results_new", args, work)
    pd.set_option("display.width", 200)
    pd.set_option("display.max_colwidth", 70)
    print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    failed = table[~table["ok"]]
    print(
        f"\n{len(table) - len(failed)} of {len(table)} checks within their limits" + (": FAILED" if len(failed) else "")
    )
    return 1 if len(failed) else 0


if __name__ == "__main__":
    sys.exit(main())
