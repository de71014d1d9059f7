"""What the localise rules call (workflow/rules/localise.smk): exactly their inputs and outputs."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..core.tables import write_csv
from ..problems import guard
from ..session.load import load_session
from ..session.truth import load_truth
from .tables import localise_session, pose_table, read_ok_frames


def localise_dots(
    session_yaml, frames, positions, pose_positions, poses=None, undistort: bool = True, starts: str = "thesis"
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """positions.csv and pose_positions.csv (§3.2, eq. 34) from frames.csv.

    ``poses``: the session's poses.csv, which the loader reads beside ``session_yaml``.
    """
    folder = Path(session_yaml).parent
    with guard("localise", Path(positions).parent / "problems.csv", folder.name):
        session = load_session(folder)
        located = localise_session(session, read_ok_frames(frames), undistort=undistort, starts=starts)
        averaged = pose_table(located, session.capture.max_error)
        write_csv(positions, located)
        write_csv(pose_positions, averaged)
    return located, averaged


def localise_figures(session_yaml, frames, positions, pose_positions, figures, truth=(), poses=None) -> Path:
    """Fig. 13-18 where the session is such an experiment, the accuracy against ``truth`` (the
    simulator's truth.yaml and truth_dots.csv, where it has them), and localise_figures.json."""
    # matplotlib only where figures are drawn: keeps the command line (and the other rules) fast
    from .figures import write_figures

    folder = Path(session_yaml).parent
    with guard("localise", Path(figures).parent / "problems.csv", folder.name):
        session = load_session(folder)
        true_poses = true_plates_in_camera(load_truth(Path(truth[0]).parent)) if truth else None
        return write_figures(
            session, read_ok_frames(frames), pd.read_csv(positions), pd.read_csv(pose_positions), figures, true_poses
        )


def true_plates_in_camera(truth) -> dict | None:
    """pose -> the true plate_in_camera (4x4) of a `session.truth.Truth`; None where it has no poses
    (a measured truth.yaml may have none: then there is nothing to compare)."""
    return {p: t.plate_in_camera.matrix for p, t in truth.poses.items()} or None
