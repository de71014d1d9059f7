"""Does the thesis analysis (`spotcal.thesis.stage.thesis_analysis`, one job) give the numbers the
separate rules gave (localise_dots, localise_figures, calibrate_camera's methods 1-3 and
incremental.csv, calibrate_figures, calibrate_dot_search)?

    PYTHONPATH=src .venv/bin/python benchmarks/thesis_same.py [--base /work/base_demo] [--tolerance 1e-9]

``--base`` holds ``raw/<session>/`` and the earlier pipeline's ``results/<session>/`` (the demo of
commit 60864a1: lab, still_110, still_80, still_40, height, tilt, dot_search). Each session is
analysed into a temporary folder from the base's frames.csv (and, for lab, the base's
calibration.json: its recommended method's poses_used are the poses methods 1-3 run on; for
dot_search, lab's calibration.json). Compared as numbers (largest absolute difference, NaN equal
to NaN): positions.csv, pose_positions.csv, incremental.csv, tables/table1_errors.csv,
tables/fig25_error_vs_position.csv, tables/table2_dot_search.csv, the localise tables, and
methods 1-3's camera_in_base and rms in thesis.json against the base calibration.json's (and
their true errors against accuracy.json). Prints one row per file; exits 1 above the tolerance.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from spotcal.thesis.stage import thesis_analysis

SESSIONS = ("lab", "still_110", "still_80", "still_40", "height", "tilt", "dot_search")
TABLES = (
    "positions.csv",
    "pose_positions.csv",
    "incremental.csv",
    "tables/table1_errors.csv",
    "tables/fig25_error_vs_position.csv",
    "tables/table2_dot_search.csv",
    "tables/localise_scatter.csv",
    "tables/localise_running_mean.csv",
    "tables/localise_height.csv",
    "tables/localise_tilt.csv",
    "tables/localise_accuracy.csv",
    "tables/localise_accuracy_frames.csv",
    "tables/localise_accuracy_pose_mean.csv",
)
THESIS_METHODS = ("method1_pose_based", "method2_point_pairs", "method3_centres_pnp")


def table_difference(ours: Path, base: Path) -> float:
    """Largest absolute difference of two CSV tables of the same columns and rows (inf where they differ
    in shape, columns or text)."""
    a, b = pd.read_csv(ours), pd.read_csv(base)
    if list(a.columns) != list(b.columns) or a.shape != b.shape:
        return float("inf")
    worst = 0.0
    for column in a.columns:
        x, y = a[column], b[column]
        if pd.api.types.is_numeric_dtype(x) and pd.api.types.is_numeric_dtype(y):
            x, y = x.to_numpy(float), y.to_numpy(float)
            if not np.array_equal(np.isnan(x), np.isnan(y)):
                return float("inf")
            worst = max(worst, float(np.nanmax(np.abs(x - y), initial=0.0)))
        elif not x.equals(y):
            return float("inf")
    return worst


def methods_difference(thesis_json: Path, calibration_json: Path, accuracy_json: Path) -> dict[str, float]:
    """Methods 1-3 of thesis.json against the base calibration.json (camera_in_base, rms, poses used)
    and accuracy.json (true errors)."""
    ours = json.loads(thesis_json.read_text())
    base = json.loads(calibration_json.read_text())["methods"]
    truth = json.loads(accuracy_json.read_text())["methods"] if accuracy_json.is_file() else {}
    out = {}
    for name in THESIS_METHODS:
        mine, theirs = ours["methods"][name], base[name]
        if mine["poses_used"] != theirs["poses_used"]:
            out[f"thesis.json {name} poses_used"] = float("inf")
        out[f"thesis.json {name} camera_in_base"] = float(
            np.max(np.abs(np.subtract(mine["camera_in_base"], theirs["camera_in_base"])))
        )
        out[f"thesis.json {name} rms_reprojection_px"] = abs(
            mine["rms_reprojection_px"] - theirs["rms_reprojection_px"]
        )
        if name in truth:  # in m and rad, as the tolerance: accuracy.json's are in mm and degrees
            mine, theirs = ours["accuracy"][name], truth[name]
            out[f"thesis.json {name} true error (m, rad)"] = max(
                abs(mine["translation_error_mm"] - theirs["translation_error_mm"]) / 1e3,
                np.radians(abs(mine["rotation_error_deg"] - theirs["rotation_error_deg"])),
            )
    return out


def analyse(base: Path, session: str, out: Path) -> Path:
    """thesis_analysis of one base session into ``out`` (its own copy of the base frames.csv)."""
    raw, results = base / "raw" / session, base / "results" / session
    out.mkdir(parents=True)
    shutil.copy(results / "frames.csv", out / "frames.csv")
    truth = [raw / name for name in ("truth.yaml", "truth_dots.csv") if (raw / name).is_file()]
    kind = {"lab": "calibration"}.get(session, "static")
    files = dict(
        session_yaml=raw / "session.yaml",
        frames=out / "frames.csv",
        positions=out / "positions.csv",
        pose_positions=out / "pose_positions.csv",
        figures=out / "thesis_figures.json",
        truth=truth,
    )
    if kind == "calibration":
        files.update(
            incremental=out / "incremental.csv", thesis=out / "thesis.json", calibration=results / "calibration.json"
        )
    elif session == "dot_search":
        files.update(named_calibration=base / "results" / "lab" / "calibration.json")
    thesis_analysis(**files)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--base", type=Path, default=Path("/work/base_demo"))
    parser.add_argument("--tolerance", type=float, default=1e-9)
    parser.add_argument("--sessions", nargs="*", default=list(SESSIONS))
    args = parser.parse_args(argv)
    worst = 0.0
    with tempfile.TemporaryDirectory(prefix="thesis_same_") as tmp:
        for session in args.sessions:
            out = analyse(args.base, session, Path(tmp) / session)
            base = args.base / "results" / session
            rows = {name: table_difference(out / name, base / name) for name in TABLES if (base / name).is_file()}
            missing = [name for name in TABLES if (base / name).is_file() and not (out / name).is_file()]
            if (out / "thesis.json").is_file():
                rows |= methods_difference(out / "thesis.json", base / "calibration.json", base / "accuracy.json")
            for name in missing:
                rows[f"{name} (not written)"] = float("inf")
            for name, difference in rows.items():
                print(f"{session:12s} {name:58s} {difference:.3g}")
                worst = max(worst, difference)
    print(f"largest difference {worst:.3g} (tolerance {args.tolerance:g})")
    return 0 if worst <= args.tolerance else 1


if __name__ == "__main__":
    sys.exit(main())
