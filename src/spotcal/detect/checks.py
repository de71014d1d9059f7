"""The detect stage's checks of a session's input: frames whose image cannot be used (before
decoding, and by their detection status) and truth files that will not be read, each recorded at
its poses.csv row (docs/robustness.md)."""

from __future__ import annotations

import pandas as pd

from ..problems import Recorder
from ..session.frames import check_frames
from ..session.model import Session
from ..session.outline import truth_notes

# Frame statuses of frames.csv that are the input's fault rather than an ordinary rejected frame.
BAD_FRAME_STATUSES = {
    "unreadable": "the image cannot be read",
    "wrong_size": "the image size differs from camera width x height in session.yaml",
    "upside_down": "the plate appears upside down (half a turn: the red dot is where the arm pose puts "
    "dot 3; docs/detection.md); mount it as in thesis §4.2, red dot on the right",
}


def check_session_input(session: Session, found: Recorder) -> set[int]:
    """Record every frame whose image cannot be used, at its poses.csv row; returns those rows.

    The detect stage calls this on loading: `check_frames` reads only headers and last bytes, so
    it names every bad frame, also those the §4.2 rule never decodes (``not_needed``). Truth files
    that will not be read are noted too (`session.outline.truth_notes`).
    """
    poses_csv = session.folder / "poses.csv"
    bad = check_frames(session)
    for r in bad.itertuples():
        found.add(poses_csv, _frame_message(r.frame, r.file, r.status, r.message), r.row)
    for path, note in truth_notes(session.folder):
        found.add(path, note)
    return set(bad["row"])


def check_detected_frames(session: Session, frames: pd.DataFrame, found: Recorder, named: set[int]) -> None:
    """One problem per frame whose detection status (frames.csv) says the input is at fault.

    Blamed on the frame's poses.csv row (frames.csv is sorted by frame id, poses.csv need not
    be); rows in ``named`` (`check_session_input` already gave their reason) are left out.
    """
    row_of = {int(f): i for i, f in enumerate(session.frames["frame"], start=1)}
    for frame, file, status in zip(frames["frame"], frames["file"], frames["status"]):
        row = row_of[int(frame)]
        if status in BAD_FRAME_STATUSES and row not in named:
            found.add(session.folder / "poses.csv", _frame_message(frame, file, status), row)


def _frame_message(frame, file, status: str, detail: str = "") -> str:
    """What is wrong with a frame in plain words, then its frames.csv status and, where known, why."""
    why = f" ({status}: {detail})" if detail else ""
    return f"frame {frame} ({file}): {BAD_FRAME_STATUSES[status]}{why}"
