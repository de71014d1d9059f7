"""Issue 15's mistakes in poses.csv on small twin sessions, through the detect and calibrate stages, and what
calibration.json's warnings say (docs/calibration.md, "Warnings"):

    .venv/bin/python benchmarks/plausibility.py [--seeds 1 2 3] [--poses 8] [--frames 3]

For each seed a lab session of ``--poses`` x ``--frames`` is rendered, its readings written as
x, y, z, qx, qy, qz, qw, and calibrated clean and with each mistake (positions in mm, quaternions
w-first or conjugated, readings shuffled, shifted by one pose, joint angles in degrees). Printed per run: refused
(the problems.csv message) or the fit's rms, its bound (`plausibility.explained_rms_px` times the
χ² factor), the rotation misfit of the readings against the images (`rotation_mismatch_rad`, the
limit `ANGLE_MISMATCH_RAD`) and every warning. Exits 1 when the clean copy warns or a mistake
passes silently.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from spotcal.calibrate import plausibility
from spotcal.calibrate.closed_forms import view_poses
from spotcal.calibrate.observations import first_effector_per_pose
from spotcal.calibrate.points import point_data
from spotcal.calibrate.stage import calibrate
from spotcal.core.io import read_json
from spotcal.core.transforms import Transform
from spotcal.detect.stage import detect
from spotcal.paths import rule_files
from spotcal.problems import read_problems
from spotcal.session.importer import poses_table
from spotcal.session.load import load_session
from spotcal.sim import simulate_session

POSE = ["x", "y", "z", "qx", "qy", "qz", "qw"]


def positions(folder) -> pd.DataFrame:
    session = load_session(folder)
    return poses_table(list(session.frames["file"]), list(session.frames["pose"]), session.effector_in_base)


def per_pose(table: pd.DataFrame, order) -> pd.DataFrame:
    """``table`` with each pose given the reading of pose ``order[pose]``."""
    readings = table.groupby("pose").head(1).set_index("pose")[POSE]
    table[POSE] = readings.iloc[np.asarray(order)].to_numpy()[table["pose"].to_numpy()]
    return table


def mistakes(folder: Path, rng) -> dict[str, pd.DataFrame]:
    poses = load_session(folder).frames["pose"].nunique()
    degrees = pd.read_csv(folder / "poses.csv")
    joints = [c for c in degrees.columns if c[0] == "q" and c[1:].isdigit()]
    degrees[joints] = np.degrees(degrees[joints])
    mm, w_first, conjugated = positions(folder), positions(folder), positions(folder)
    mm[POSE[:3]] *= 1000
    w_first[POSE[3:]] = w_first[["qw", "qx", "qy", "qz"]].to_numpy()
    conjugated[["qx", "qy", "qz"]] *= -1
    shuffle = rng.permutation(poses)
    while (shuffle == np.arange(poses)).any():
        shuffle = rng.permutation(poses)
    return {
        "clean": positions(folder),
        "millimetres": mm,
        "w_first": w_first,
        "conjugated": conjugated,
        "shuffled": per_pose(positions(folder), shuffle),
        "shifted": per_pose(positions(folder), np.roll(np.arange(poses), 1)),
        "degrees": degrees,
    }


def margins(folder: Path, out: Path, found: dict) -> str:
    """The fit's rms against its bound, and the readings' rotation misfit against its limit."""
    session = load_session(folder)
    table = pd.read_csv(out / "points.csv")
    points = point_data(table, first_effector_per_pose(session), session.target.points_m, session.setup, "", "plate")
    kept = points.subset(np.searchsorted(points.poses, found["methods"][found["method"]]["poses_used"]))
    sensor = Transform.from_matrix(found["camera_in_base"], "camera", "base")
    mount = Transform.from_matrix(found["plate_in_effector"], "plate", "effector")
    dof = int(kept.seen.sum()) * 2 - (12 if found["target_mount_estimated"] else 6)
    # the bound depends on the geometry only, not on where the points are: the detected centroids serve
    bound = plausibility.explained_rms_px(kept, session.camera, sensor, mount, points.pixel_px)
    bound *= plausibility.chi2_factor(dof)
    misfit = plausibility.rotation_mismatch_rad(points.chain, view_poses(points, session.camera))
    rms = found["methods"][found["method"]]["rms_reprojection_px"]
    return (
        f"rms {rms:.3g} px (bound {bound:.3g}), rotation misfit {np.degrees(misfit):.3g}° "
        f"(limit {np.degrees(plausibility.ANGLE_MISMATCH_RAD):g}°)"
    )


def run(folder: Path, out: Path) -> tuple[dict | None, str]:
    try:  # a reading no lab has (millimetres as metres) is refused by detect already
        detect(**{**rule_files("detect", folder, out), "figures": None})
        calibrate(**{**rule_files("calibrate", folder, out), "figures": None}, bootstrap=10)
    except SystemExit:
        return None, "; ".join(
            p.message for p in read_problems(out / "problems.csv") if p.stage in ("detect", "calibrate")
        )
    found = read_json(out / "calibration.json")
    return found, margins(folder, out, found)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--poses", type=int, default=8)
    parser.add_argument("--frames", type=int, default=3)
    args = parser.parse_args(argv)
    failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for seed in args.seeds:
            good = Path(tmp) / f"good{seed}" / "lab"
            simulate_session(good, "lab", seed, poses=args.poses, frames=args.frames)
            for name, table in mistakes(good, np.random.default_rng(seed)).items():
                folder = Path(tmp) / f"{seed}_{name}" / "lab"
                shutil.copytree(good, folder)
                table.to_csv(folder / "poses.csv", index=False, float_format="%.9f")
                found, said = run(folder, folder.parent / "results")
                warnings = [] if found is None else found["warnings"]
                print(f"seed {seed} {name}: {'refused: ' if found is None else ''}{said}")
                for sentence in warnings:
                    print(f"    {sentence}")
                named = bool(warnings) or (found is None and not said.startswith("failed"))  # not a crash
                failed += (name == "clean") == named
    print("every mistake refused or warned, the clean copies silent" if not failed else f"{failed} runs wrong")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
