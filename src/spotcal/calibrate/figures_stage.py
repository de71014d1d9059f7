"""What the calibrate rules that only draw call (workflow/rules/calibrate.smk): Fig. 22–25 and
Table 1 from calibration.json, Table 2 of a dot search. Apart from `spotcal.calibrate.stage` so
that these jobs import the figures' matplotlib but not the fitting's scipy (issue 14)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..core.errors import SessionError
from ..core.io import read_json
from ..core.tables import write_csv
from ..core.transforms import Transform
from ..problems import guard
from ..session.load import load_session
from ..thesis.metrics import INCREMENTAL_COLUMNS, dot_search_table
from .figures import write_dot_search, write_figures
from .observations import CALIBRATE_FIRST, first_effector_per_pose, read_pose_positions


def calibrate_figures(session_yaml, pose_positions, calibration, incremental, figures, accuracy=(), poses=None) -> Path:
    """Fig. 22–25, Table 1 (and the accuracy table where ``accuracy`` is given), calibrate_figures.json."""
    with guard("calibrate", Path(figures).parent / "problems.csv", Path(session_yaml).parent.name):
        session = load_session(Path(session_yaml).parent)
        found = read_json(calibration, CALIBRATE_FIRST)
        steps = pd.read_csv(incremental)[INCREMENTAL_COLUMNS]
        used = sorted(found["methods"][found["method"]]["poses_used"])
        effector = first_effector_per_pose(session)
        plate = np.asarray(found["plate_in_effector"])
        in_base = np.stack([(effector[p] @ plate)[:3, 3] for p in used])
        in_camera = read_pose_positions(pose_positions).reindex(used)[["X", "Y", "Z"]].to_numpy(float)
        for path in accuracy:
            # accuracy.py pulls in the ideal bound's scipy; only a session with truth has accuracy.json,
            # so this rule and the command line stay fast without it
            from .accuracy import accuracy_table

            write_csv(Path(figures).parent / "tables" / "calibration_accuracy.csv", accuracy_table(read_json(path)))
        return write_figures(found, steps, used, in_camera, in_base, figures)


def measured_points(session) -> pd.DataFrame:
    """gx, gy, gz of each pose of a static session (first row of the pose), indexed by pose."""
    path = session.folder / "poses.csv"
    missing = [c for c in ("gx", "gy", "gz") if c not in session.frames.columns]
    if missing:
        raise SessionError(path, f"the dot-search validation needs columns gx, gy, gz (missing {', '.join(missing)})")
    first = session.frames.groupby("pose", sort=True).head(1).set_index("pose")
    return first[["gx", "gy", "gz"]].apply(pd.to_numeric, errors="coerce")


def calibrate_dot_search(session_yaml, pose_positions, figures, calibration=None, poses=None) -> Path:
    """Table 2: the static session's localised points mapped to base with the named calibration
    (``calibration``: its calibration.json; none when session.yaml names no calibration session
    of the run, which is then the problem recorded)."""
    with guard("calibrate", Path(figures).parent / "problems.csv", Path(session_yaml).parent.name):
        session = load_session(Path(session_yaml).parent)
        if not calibration:
            raise SessionError(
                session_yaml,
                f"calibration: {session.calibration!r} is not a calibration session of this run: it must name "
                f"a folder beside this one ({session.folder.parent}) whose session.yaml has kind: calibration",
            )
        found = read_json(calibration, CALIBRATE_FIRST)
        if found.get("session") != session.calibration:
            raise SessionError(
                calibration,
                f"is the calibration of {found.get('session')!r}, but session.yaml names {session.calibration!r}",
            )
        measured = measured_points(session)
        located = read_pose_positions(pose_positions)
        used = sorted(set(measured.index) & set(located.index))
        camera_in_base = Transform.from_matrix(found["camera_in_base"], "camera", "base")
        table = dot_search_table(
            camera_in_base, used, located.loc[used, ["X", "Y", "Z"]].to_numpy(float), measured.loc[used].to_numpy(float)
        )
        return write_dot_search(table, found["session"], figures)
