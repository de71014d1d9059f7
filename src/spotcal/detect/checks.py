"""The detect stage's checks of a session's input: frames whose image cannot be used (before
decoding, and by their detection status) and truth files that will not be read, each recorded at
its poses.csv row (docs/robustness.md); and, for the later stages of a board or points session,
whether enough frames show the target (`require_target_found`)."""

from __future__ import annotations

import pandas as pd

from ..core.errors import SessionError
from ..core.tables import read_csv_checked
from ..problems import Recorder
from ..session.frames import check_frames
from ..session.model import Session
from ..session.outline import truth_notes

# Frame statuses of frames.csv that are the input's fault rather than an ordinary rejected frame.
BAD_FRAME_STATUSES = {
    "unreadable": "the image cannot be read",
    "wrong_size": "the image size differs from camera width x height in session.yaml",
    "too_few_points": "observations.csv gives fewer than 4 of its points, too few for a view's pose; left out",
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
    named = f" ({file})" if isinstance(file, str) and file else ""  # observations.csv's frames have no file
    return f"frame {frame}{named}: {BAD_FRAME_STATUSES[status]}{why}"


TARGET_HINTS = {
    "chessboard": "pattern counts the inner corners, squares - 1 each way",
    "charuco": "pattern counts the squares; dictionary names the printed markers' family",
}


def require_target_found(session: Session, frames_csv, minimum: int) -> None:
    """Refuse a session in which fewer than ``minimum`` poses have a frame ``ok`` (frames.csv),
    with the reason that explains the most: when most frames' target was not found, the target
    block of session.yaml (the detector's own words for the first such frame, e.g. "0 ChArUco
    corners from 0 DICT_5X5_100 markers"), otherwise the frames' most common status. Every later
    check (too few views, the arm's motions, the lens) would only be a consequence."""
    table = read_csv_checked(frames_csv, ["frame", "pose", "status", "message"], "written by the detect stage")
    ok = table.loc[table["status"] == "ok", "pose"].nunique()
    if ok >= minimum:
        return
    if table.empty:
        raise SessionError(session.folder / "poses.csv", "no frames: poses.csv lists no image to find the target in")
    if table["pose"].nunique() < minimum:
        raise SessionError(
            session.folder / "poses.csv",
            f"only {table['pose'].nunique()} arm pose(s) ({len(table)} frames); the calibration needs at least "
            f"{minimum}, each with the target in view: add poses",
        )
    status = table["status"].value_counts().idxmax()
    first = table[table["status"] == status].iloc[0]
    seen = (
        f"{ok} pose(s) of {table['pose'].nunique()} with the target found, {minimum} needed; "
        f"{(table['status'] == status).sum()} of {len(table)} frames {status} (frames.csv, frame {first['frame']}: "
        f"{first['message']})"
    )
    if status != "not_found":
        raise SessionError(frames_csv, f"too few usable frames: {seen}")
    target = session.target
    raise SessionError(
        session.folder / "session.yaml",
        f"target: the {target.type.replace('_', ' ')} session.yaml describes is not in the images: {seen}; "
        f"check the target block ({TARGET_HINTS.get(target.type, 'its pattern and spacing')}) against the printed one",
    )


SAME_READING_M, SAME_READING_DEG = 0.001, 0.5  # the frames of one pose: far above a still arm's reading jitter


def check_pose_table(session: Session) -> None:
    """Refuse a poses.csv whose rows contradict what a row is, one image at one arm pose: an image
    named by rows of different poses (every row naming one file), or rows of one pose with
    different readings (every frame given one pose id). Either would surface only as its
    consequences, every view inconsistent with the others or too few poses."""
    poses_csv, table = session.folder / "poses.csv", session.frames.reset_index(drop=True)
    first_row: dict[str, tuple[int, int]] = {}
    for row, (pose, file) in enumerate(zip(table["pose"], table["file"].fillna("").astype(str)), start=1):
        if not file:
            continue
        seen = first_row.setdefault(file, (row, int(pose)))
        if seen[1] != int(pose):
            raise SessionError(
                poses_csv,
                f"file '{file}' is named at pose {seen[1]} (row {seen[0]}) and at pose {int(pose)}: an image is "
                "taken at one arm pose; give each row its own image file",
                row,
            )
    if session.effector_in_base is None:
        return
    first_of_pose: dict[int, int] = {}
    for row, pose in enumerate(table["pose"].astype(int), start=1):
        first = first_of_pose.setdefault(pose, row)
        metres, degrees = session.effector_in_base[first - 1].distance_to(session.effector_in_base[row - 1])
        if metres > SAME_READING_M or degrees > SAME_READING_DEG:
            raise SessionError(
                poses_csv,
                f"row {row} gives pose {pose} another arm reading than row {first} ({metres * 1e3:.3g} mm, "
                f"{degrees:.3g}° apart): the frames of one pose share its reading; give each arm pose its own "
                "id in column 'pose'",
                row,
            )
