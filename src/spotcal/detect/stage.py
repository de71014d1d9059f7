"""What the detect rule calls (workflow/rules/detect.smk): exactly its inputs and outputs."""

from __future__ import annotations

import logging
from pathlib import Path

import pandas as pd

from ..core.io import write_csv
from ..problems import check_detected_frames, check_session_input, guard
from ..session.load import load_session
from .pipeline import detect_session

log = logging.getLogger("spotcal.detect")


def detect_dots(
    session_yaml, frames, detection_poses, figures=None, steps=None, poses=None, threads: int = 1
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """frames.csv and detection_poses.csv of a session, and its figures (the testing-mode ``steps``
    PNG, the others beside it, listed in ``figures``) unless ``figures`` is None, decoding on
    ``threads`` threads. Bad input ends in problems.csv (`spotcal.problems.guard`).

    ``poses``: the session's poses.csv, which the loader reads beside ``session_yaml``.
    """
    folder = Path(session_yaml).parent
    with guard("detect", Path(frames).parent / "problems.csv", folder.name) as recorder:
        session = load_session(folder)
        named = check_session_input(session, recorder)
        found, per_pose = detect_session(session, threads=threads)
        write_csv(frames, found)
        write_csv(detection_poses, per_pose)
        check_detected_frames(session, found, recorder, named)
        counts = found["status"].value_counts().sort_index()
        log.info("%s: %s", session.name, ", ".join(f"{s} {n}" for s, n in counts.items()))
        if figures is not None:
            # matplotlib only where figures are drawn: keeps the command line (and the other rules) fast
            from .figures import write_figures

            write_figures(session, found, per_pose, figures, steps)
    return found, per_pose
