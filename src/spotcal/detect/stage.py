"""What the detect rule calls (workflow/rules/detect.smk): exactly its inputs and outputs, for
every target (the four-dot plate's thresholding and segmentation, thesis §3.1; a board's detector;
a session's observations.csv)."""

from __future__ import annotations

import logging
from pathlib import Path

import pandas as pd

from ..core.tables import write_csv
from ..problems import guard
from ..session.load import load_session
from .checks import check_detected_frames, check_pose_table, check_session_input
from .pipeline import detect_session, poses_of
from .points import detect_points_of, dots_as_points

log = logging.getLogger("spotcal.detect")


def detect(
    session_yaml,
    frames,
    points,
    detection_poses,
    figures=None,
    poses=None,
    observations=None,
    target_points=None,
    threads: int = 1,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """frames.csv, points.csv and detection_poses.csv of a session of any target, and its figures
    listed in ``figures`` unless that is None; frames decoded and detected on ``threads`` threads. Bad
    input ends in problems.csv (`spotcal.problems.guard`).

    The four-dot plate's points are its dots 1..4 as points 0..3 of the frames its §4.2 rule
    accepted; any other target's are its detector's (or observations.csv's). ``poses``,
    ``observations``, ``target_points``: the files the loader reads beside ``session_yaml``.
    """
    folder = Path(session_yaml).parent
    with guard("detect", Path(frames).parent / "problems.csv", folder.name) as recorder:
        session = load_session(folder)
        check_pose_table(session)
        named = check_session_input(session, recorder)
        if session.target.type == "four_dots":
            found, per_pose = detect_session(session, threads=threads)
            table = dots_as_points(found)
        else:
            found, table = detect_points_of(session, threads)
            per_pose = poses_of(found)
        write_csv(frames, found)
        write_csv(points, table)
        write_csv(detection_poses, per_pose)
        check_detected_frames(session, found, recorder, named)
        _log_counts(session.name, found)
        if figures is not None:
            _write_figures(session, found, per_pose, table, figures)
    return found, table


def _write_figures(session, frames, per_pose, points, figures) -> None:
    # matplotlib only where figures are drawn: keeps the command line (and the other rules) fast
    from .figures import write_board_figures, write_figures

    if session.target.type == "four_dots":
        write_figures(session, frames, per_pose, figures)
    else:
        write_board_figures(session, frames, points, figures)


def _log_counts(name: str, frames: pd.DataFrame) -> None:
    counts = frames["status"].value_counts().sort_index()
    log.info("%s: %s", name, ", ".join(f"{s} {n}" for s, n in counts.items()))
