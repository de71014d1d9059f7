"""Which chessboard searches detection runs (issue 26), by what each gives and costs, in one run.

For each of `MODES` (`spotcal.detect.boards.CHESSBOARD_SEARCHES`: the flag sets of
``findChessboardCornersSB`` tried in turn until one finds the board) the chain detect -> intrinsics
-> calibrate as the workflow runs it (figures left out) on the real kuka2_eyeinhand (28 views
1920x1200, ../shared/real) and on twin chessboard sessions (`spotcal simulate --scenario chessboard
--no-camera-in-session`, 20 views 768x576, eye-in-hand seeds 1-3, eye-to-hand seeds 1-2; rendered
into ``--twin`` once, not timed). Printed per session and mode: the detector's CPU seconds a view
(on one thread, the frames decoded before the clock), views found, corner agreement (twin: median
and p95 distance to the true corners; kuka2: to the corners of `REFERENCE`), intrinsics RMS,
leave-one-pose-out px median / p95, the answer's translation and (twin) its true error in mm and
degrees, (kuka2) its distance from `REFERENCE`'s answer. A mode whose points.csv is byte-identical
to one already calibrated reuses that calibration (the same input gives the same answer).
Then the views found when kuka2's frames are shrunk (a quarter, a fifth) and blurred (σ 2 px),
where the searches differ in what they find.

    .venv/bin/python benchmarks/chessboard_flags.py [--real ../shared/real] [--twin DIR] [--bootstrap 10]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from spotcal.calibrate.accuracy import pose_errors
from spotcal.calibrate.stage import calibrate
from spotcal.core.io import read_json
from spotcal.core.transforms import Transform
from spotcal.detect import boards
from spotcal.detect.stage import detect
from spotcal.intrinsics.stage import estimate_intrinsics
from spotcal.paths import rule_files
from spotcal.session.load import load_session
from spotcal.session.truth import load_target_truth

ROOT = Path(__file__).resolve().parents[1]
EXHAUSTIVE, ACCURACY = cv2.CALIB_CB_EXHAUSTIVE, cv2.CALIB_CB_ACCURACY
MODES = {
    "default": (0,),
    "exhaustive": (EXHAUSTIVE,),
    "exhaustive|accuracy": (EXHAUSTIVE | ACCURACY,),
    "exhaustive, accuracy on a miss": (EXHAUSTIVE, EXHAUSTIVE | ACCURACY),
}
REFERENCE = "exhaustive|accuracy"  # the flags before 2026-12-25: what the real session's corners are compared with
TWINS = {"eih_1": ("eye_in_hand", 1), "eih_2": ("eye_in_hand", 2), "eih_3": ("eye_in_hand", 3)}
TWINS |= {"eth_1": ("eye_to_hand", 1), "eth_2": ("eye_to_hand", 2)}
SHRUNK = (4, 5)  # kuka2's frames shrunk by these factors, then blurred
BLUR_SIGMA_PX = 2.0


def render_twins(folder: Path) -> list[Path]:
    spotcal = str(Path(sys.executable).with_name("spotcal"))
    for name, (setup, seed) in TWINS.items():
        if not (folder / name / "session.yaml").is_file():
            options = ["--scenario", "chessboard", "--seed", str(seed), "--setup", setup, "--no-camera-in-session"]
            subprocess.run([spotcal, "simulate", str(folder / name), *options], check=True, capture_output=True)
    return [folder / name for name in TWINS]


def detector_s_per_view(session) -> float:
    """CPU seconds a view of the detector alone (the searches set), the frames decoded beforehand."""
    greys = [boards.read_grey(session.frame_path(i)) for i in range(len(session.frames))]
    cpu = time.process_time()
    for grey in greys:
        boards.find_board(grey, session.target)
    return (time.process_time() - cpu) / len(greys)


def calibrated(folder: Path, out: Path, bootstrap: int) -> tuple[dict, dict]:
    """calibration.json and camera.json of the chain intrinsics -> calibrate on ``out``'s detection."""
    estimate_intrinsics(**{**rule_files("intrinsics", folder, out), "figures": None})
    camera = [out / "camera.json"]
    calibrate(**{**rule_files("calibrate", folder, out), "figures": None}, camera=camera, bootstrap=bootstrap)
    return read_json(out / "calibration.json"), read_json(out / "camera.json")


def corner_distances(points: pd.DataFrame, reference: pd.DataFrame) -> np.ndarray:
    """Pixel distance of every (frame, point) of ``points`` to the same one in ``reference``."""
    both = points.merge(reference, on=["frame", "point"], suffixes=("", "_ref"))
    return np.hypot(both["u"] - both["u_ref"], both["v"] - both["v_ref"]).to_numpy()


def run_modes(folder: Path, work: Path, bootstrap: int) -> list[dict]:
    session = load_session(folder)
    truth = load_target_truth(folder) if (folder / "truth.yaml").is_file() else None
    rows, done = [], {}
    for mode, searches in MODES.items():
        boards.CHESSBOARD_SEARCHES = searches
        out = work / folder.name / mode.replace(" ", "_").replace(",", "").replace("|", "+")
        out.mkdir(parents=True)
        s_per_view = detector_s_per_view(session)
        detect(**{**rule_files("detect", folder, out), "figures": None})
        points_csv = (out / "points.csv").read_bytes()
        if points_csv not in done:
            done[points_csv] = (*calibrated(folder, out, bootstrap), pd.read_csv(out / "points.csv"))
        calibration, camera, points = done[points_csv]
        frames, loo = pd.read_csv(out / "frames.csv"), calibration["validation"]
        rows.append(
            {
                "session": folder.name,
                "mode": mode,
                "s/view": s_per_view,
                "views": f"{int((frames['status'] == 'ok').sum())}/{len(frames)}",
                "rms px": camera["rms_px"],
                "loo px": f"{loo['loo_px_median']:.3f} / {loo['loo_px_p95']:.3f}",
                **_answer(calibration, truth, points),
            }
        )
    return rows


def _answer(calibration: dict, truth, points: pd.DataFrame) -> dict:
    name = "camera_in_base" if calibration["setup"] == "eye_to_hand" else "camera_in_effector"
    parent = name.removeprefix("camera_in_")
    answer = Transform.from_matrix(calibration[name], "camera", parent)
    row = {"answer mm": np.round(answer.translation_m * 1e3, 3).tolist(), "_answer": answer, "_points": points}
    if truth is not None:
        errors = pose_errors(answer, truth.rig)
        distances = corner_distances(points, truth.points)
        row |= {"corner px": f"{np.median(distances):.4f} / {np.percentile(distances, 95):.4f}"}
        row |= {"true mm": errors["translation_error_mm"], "true deg": errors["rotation_error_deg"]}
    return row


def against_reference(rows: list[dict]) -> None:
    """The real session's corners and answer against `REFERENCE`'s (no truth there)."""
    reference = next(r for r in rows if r["mode"] == REFERENCE)
    for row in rows:
        distances = corner_distances(row["_points"], reference["_points"])
        dt, da = row["_answer"].distance_to(reference["_answer"])
        row |= {"corner px": f"{np.median(distances):.4f} / {np.percentile(distances, 95):.4f}"}
        row |= {"vs ref mm": dt * 1e3, "vs ref deg": da}


def shrunk_views_found(folder: Path) -> pd.DataFrame:
    """Views found per mode when the real frames are shrunk by `SHRUNK` and blurred."""
    session = load_session(folder)
    greys = [boards.read_grey(session.frame_path(i)) for i in range(len(session.frames))]
    rows = []
    for factor in SHRUNK:
        small = [
            cv2.GaussianBlur(
                cv2.resize(g, None, fx=1 / factor, fy=1 / factor, interpolation=cv2.INTER_AREA), (0, 0), BLUR_SIGMA_PX
            )
            for g in greys
        ]
        row = {"frames": f"1/{factor} size, blur {BLUR_SIGMA_PX:g} px"}
        for mode, searches in MODES.items():
            boards.CHESSBOARD_SEARCHES = searches
            found = sum(boards.find_board(g, session.target).status == "ok" for g in small)
            row[mode] = f"{found}/{len(small)}"
        rows.append(row)
    return pd.DataFrame(rows)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--real", type=Path, default=None, help="default: ../shared/real above the checkout")
    parser.add_argument("--twin", type=Path, default=ROOT / "benchmarks" / "out" / "chessboard_twins")
    parser.add_argument("--bootstrap", type=int, default=10, help="bootstrap resamples of each calibration")
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from detect_real import real_folder
    from real import kuka2_session

    source = (args.real or real_folder()) / "kuka2_eyeinhand"
    pd.set_option("display.width", 200)
    with tempfile.TemporaryDirectory(prefix="spotcal-flags-") as tmp:
        work = Path(tmp)
        if source.is_dir():
            kuka2 = kuka2_session(source, work / "raw" / "kuka2_eyeinhand")
            rows = run_modes(kuka2, work / "results", args.bootstrap)
            against_reference(rows)
            print(_table(rows).to_string(index=False))
            print(shrunk_views_found(kuka2).to_string(index=False))
        else:
            print(f"kuka2_eyeinhand skipped: not in {source.parent} (the real datasets are not part of the project)")
        rows = [
            row for folder in render_twins(args.twin) for row in run_modes(folder, work / "results", args.bootstrap)
        ]
        print(_table(rows).to_string(index=False))
    return 0


def _table(rows: list[dict]) -> pd.DataFrame:
    return pd.DataFrame([{k: v for k, v in row.items() if not k.startswith("_")} for row in rows]).round(4)


if __name__ == "__main__":
    sys.exit(main())
