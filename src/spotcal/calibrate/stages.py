"""The calibrate stage's steps as the workflow and the CLI run them, each inside the problems guard."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..io import read_json, write_csv, write_json
from ..metrics import INCREMENTAL_COLUMNS, dot_search_table
from ..problems import check_calibration_geometry, guard
from ..session import SessionError, load_session
from ..transforms import Transform
from .methods import centres_in_base
from .observations import first_effector_per_pose, pose_data, read_pose_positions

DEFAULT_BOOTSTRAP = 200
DEFAULT_TRIALS = 200
CALIBRATE_FIRST = "run the calibrate stage first"


def calibrate_stage(session_dir, frames_csv, positions_csv, out_dir, bootstrap: int = DEFAULT_BOOTSTRAP) -> list[Path]:
    """calibration.json, incremental.csv, camera_in_base.ros.yaml, camera_in_base.txt."""
    from .outputs import write_outputs
    from .pipeline import calibrate

    out_dir = Path(out_dir)
    with guard("calibrate", out_dir / "problems.csv", Path(session_dir).name) as recorder:
        session = load_session(session_dir)
        data, dropped, pixel_px = pose_data(session, frames_csv, positions_csv)
        check_calibration_geometry(session, centres_in_base(data, session.plate.in_effector), frames_csv, recorder)
        return write_outputs(calibrate(session, data, dropped, pixel_px, frames_csv, bootstrap), out_dir)


def accuracy_stage(session_dir, frames_csv, out_dir, trials: int = DEFAULT_TRIALS) -> Path:
    """accuracy.json of a simulated session: true errors and the ideal bound."""
    from ..truth import load_truth
    from .accuracy import accuracy_document

    out_dir = Path(out_dir)
    with guard("calibrate", out_dir / "problems.csv", Path(session_dir).name):
        session = load_session(session_dir)
        calibration = read_json(out_dir / "calibration.json", CALIBRATE_FIRST)
        document = accuracy_document(session, load_truth(session_dir), calibration, frames_csv, trials)
        return write_json(out_dir / "accuracy.json", document)


def figures_stage(session_dir, positions_csv, out_dir) -> Path:
    """Fig. 22–25, Table 1 (and the accuracy table where accuracy.json exists), calibrate_figures.json."""
    from ..plots.calibrate import figure_outputs
    from .accuracy import accuracy_table

    out_dir = Path(out_dir)
    with guard("calibrate", out_dir / "problems.csv", Path(session_dir).name):
        session = load_session(session_dir)
        calibration = read_json(out_dir / "calibration.json", CALIBRATE_FIRST)
        incremental = pd.read_csv(out_dir / "incremental.csv")[INCREMENTAL_COLUMNS]
        poses = sorted(calibration["methods"][calibration["method"]]["poses_used"])
        effector = first_effector_per_pose(session)
        plate = np.asarray(calibration["plate_in_effector"])
        in_base = np.stack([(effector[p] @ plate)[:3, 3] for p in poses])
        in_camera = read_pose_positions(positions_csv).reindex(poses)[["X", "Y", "Z"]].to_numpy(float)
        if (out_dir / "accuracy.json").is_file():
            write_csv(out_dir / "tables" / "calibration_accuracy.csv", accuracy_table(read_json(out_dir / "accuracy.json")))
        return figure_outputs(calibration, incremental, poses, in_camera, in_base, out_dir)


def measured_points(session) -> pd.DataFrame:
    """gx, gy, gz of each pose of a static session (first row of the pose), indexed by pose."""
    path = session.folder / "poses.csv"
    missing = [c for c in ("gx", "gy", "gz") if c not in session.frames.columns]
    if missing:
        raise SessionError(path, f"the dot-search validation needs columns gx, gy, gz (missing {', '.join(missing)})")
    first = session.frames.groupby("pose", sort=True).head(1).set_index("pose")
    return first[["gx", "gy", "gz"]].apply(pd.to_numeric, errors="coerce")


def dot_search_stage(session_dir, positions_csv, calibration_json, out_dir) -> Path:
    """Table 2: the static session's localised points mapped to base with the named calibration."""
    from ..plots.calibrate import dot_search_outputs

    out_dir = Path(out_dir)
    with guard("calibrate", out_dir / "problems.csv", Path(session_dir).name):
        session = load_session(session_dir)
        calibration = read_json(calibration_json, CALIBRATE_FIRST)
        if calibration.get("session") != session.calibration:
            raise SessionError(calibration_json, f"is the calibration of {calibration.get('session')!r}, "
                                                 f"but session.yaml names {session.calibration!r}")
        measured = measured_points(session)
        located = read_pose_positions(positions_csv)
        poses = sorted(set(measured.index) & set(located.index))
        camera_in_base = Transform.from_matrix(calibration["camera_in_base"], "camera", "base")
        table = dot_search_table(camera_in_base, poses, located.loc[poses, ["X", "Y", "Z"]].to_numpy(float),
                                 measured.loc[poses].to_numpy(float))
        return dot_search_outputs(table, calibration["session"], out_dir)
