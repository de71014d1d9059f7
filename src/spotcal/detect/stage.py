"""What the detect rules call (workflow/rules/detect.smk): exactly their inputs and outputs.

``detect_dots`` is the four-dot plate's (thesis §3.1); ``detect_points`` every other target's and
every session with observations.csv.
"""

from __future__ import annotations

import logging
from pathlib import Path

import pandas as pd

from ..core.errors import SessionError
from ..core.tables import write_csv
from ..problems import guard
from ..session.load import load_session
from .checks import check_detected_frames, check_session_input
from .pipeline import detect_session
from .points import detect_points_of, dots_as_points

log = logging.getLogger("spotcal.detect")


def detect_dots(
    session_yaml, frames, detection_poses, figures=None, steps=None, poses=None, points=None, threads: int = 1
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """frames.csv and detection_poses.csv of a session, and its figures (the testing-mode ``steps``
    PNG, the others beside it, listed in ``figures``) unless ``figures`` is None, decoding on
    ``threads`` threads. Bad input ends in problems.csv (`spotcal.problems.guard`).

    ``poses``: the session's poses.csv, which the loader reads beside ``session_yaml``;
    ``points``: where to write points.csv too (the ok frames' dots 1..4 as points 0..3), if given.
    """
    folder = Path(session_yaml).parent
    with guard("detect", Path(frames).parent / "problems.csv", folder.name) as recorder:
        session = load_session(folder)
        named = check_session_input(session, recorder)
        found, per_pose = detect_session(session, threads=threads)
        write_csv(frames, found)
        write_csv(detection_poses, per_pose)
        if points is not None:
            write_csv(points, dots_as_points(found))
        check_detected_frames(session, found, recorder, named)
        _log_counts(session.name, found)
        if figures is not None:
            # matplotlib only where figures are drawn: keeps the command line (and the other rules) fast
            from .figures import write_figures

            write_figures(session, found, per_pose, figures, steps)
    return found, per_pose


def _log_counts(name: str, frames: pd.DataFrame) -> None:
    counts = frames["status"].value_counts().sort_index()
    log.info("%s: %s", name, ", ".join(f"{s} {n}" for s, n in counts.items()))


def detect_points(
    session_yaml, frames, points, figures=None, poses=None, observations=None, target_points=None
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """frames.csv and points.csv of a session whose target is not the four-dot plate (or the points
    of its observations.csv), and its figures listed in ``figures`` unless that is None.

    ``poses``, ``observations``, ``target_points``: the files the loader reads beside ``session_yaml``.
    """
    folder = Path(session_yaml).parent
    with guard("detect", Path(frames).parent / "problems.csv", folder.name) as recorder:
        session = load_session(folder)
        if session.target.type == "four_dots":
            raise SessionError(Path(session_yaml), "target: the four-dot plate is detected by detect_dots")
        named = check_session_input(session, recorder)
        found, table = detect_points_of(session)
        write_csv(frames, found)
        write_csv(points, table)
        check_detected_frames(session, found, recorder, named)
        _log_counts(session.name, found)
        if figures is not None:
            # matplotlib only where figures are drawn: keeps the command line (and the other rules) fast
            from .figures import write_board_figures

            write_board_figures(session, found, table, figures)
    return found, table
