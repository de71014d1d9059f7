"""Which arm reading each image belongs to, where the views disagree with the readings as read
(issue 29; docs/robustness.md, "Board and points sessions: the cause, not its consequences").

A view whose turn against the others differs from the robot's is `inconsistent_numbering`
(`numbering.consistent_across_views`). When images and readings are paired wrongly, every view
disagrees, and calling each one inconsistent hides the one cause. So, before that, the same test
is made under the pairings a user gets by mistake: the readings shifted by one pose (a reading
recorded before the arm moved, or one dropped), and the rows listed in file-name order
(``frame_10.png`` before ``frame_2.png``) beside readings in the order they were taken. The
pairing under which the most views agree with the robot is named, at the first row it moves,
where fewer than `EXPLAINS` of the views agree as read and it explains at least that share of
its views, and more than the readings as read do.
"""

from __future__ import annotations

import re

import numpy as np

from ..core.errors import SessionError
from ..session.model import Session
from .numbering import MIN_VIEWS, TOLERANCE_DEG, consistent_across_views

EXPLAINS = 0.5  # share of the views a pairing must make agree with the robot to be named
NUMBER = re.compile(r"(\d+)\D*$")  # the last number in a file name: frame_10.png -> 10
LATE = "each image belongs to the reading poses.csv gives the pose before it: move every reading one pose later"
EARLY = "each image belongs to the reading poses.csv gives the pose after it: move every reading one pose earlier"


def _agreeing(board, effector, may_turn: bool) -> np.ndarray:
    return consistent_across_views(board, effector, may_turn)[1] <= TOLERANCE_DEG


def _shifted(session: Session, rows: list[int], step: int) -> tuple[list[int], list[int]]:
    """(positions in ``rows``, reading rows): each view paired with the first row of pose + ``step``."""
    poses = session.frames["pose"].to_numpy()
    first = {int(p): int(np.flatnonzero(poses == p)[0]) for p in np.unique(poses)}
    kept = [k for k, r in enumerate(rows) if int(poses[r]) + step in first]
    return kept, [first[int(poses[rows[k]]) + step] for k in kept]


def name_order(files) -> np.ndarray | None:
    """Row -> the row whose reading its image belongs to, had the rows been sorted by file name
    beside readings in the order taken (the images' last numbers ranked); None where a file has no
    number, two share one, or the rows already run in their numbers' order."""
    found = [NUMBER.search(str(f)) for f in files]
    if not all(found):
        return None
    numbers = np.array([int(m.group(1)) for m in found])
    if len(np.unique(numbers)) < len(numbers) or (np.diff(numbers) > 0).all():
        return None
    return np.argsort(np.argsort(numbers, kind="stable"), kind="stable")


def _example(files) -> str:
    """Two file names in poses.csv's order that their numbers put the other way round."""
    numbers = [int(NUMBER.search(str(f)).group(1)) for f in files]
    i = next(i for i in range(len(numbers) - 1) if numbers[i] > numbers[i + 1])
    return f"{files[i]} before {files[i + 1]}"


def pairings(session: Session, rows: list[int]) -> dict[str, tuple[list[int], list[int], str]]:
    """What a user may have paired wrongly -> (positions in ``rows`` it pairs, their reading rows, the fix)."""
    out = {LATE: (*_shifted(session, rows, -1), "the first pose then has none")}
    out[EARLY] = (*_shifted(session, rows, 1), "the last pose then has none")
    files = session.frames["file"].fillna("").astype(str).to_numpy()
    order = name_order(files)
    if order is not None:
        cause = (
            f"poses.csv lists the images in file-name order ({_example(files)}) beside readings in the order they "
            "were taken: list the rows by the images' numbers (or number the files with leading zeros)"
        )
        out[cause] = (list(range(len(rows))), [int(order[r]) for r in rows], "")
    return out


def check_pairing(session: Session, rows: list[int], board, agree_as_read: np.ndarray, may_turn: bool) -> None:
    """Refuse, at poses.csv's first row it moves, the pairing of `pairings` under which the most
    of the views (``rows`` of session.frames, ``board`` their target_in_camera rotations) agree with
    the robot, where fewer than `EXPLAINS` of them agree as read (``agree_as_read``: which do) and
    it explains at least that share, and more."""
    if agree_as_read.mean() >= EXPLAINS:
        return
    board, best = np.asarray(board, float), None
    for cause, (kept, readings, note) in pairings(session, rows).items():
        if len(kept) < MIN_VIEWS:
            continue
        effector = np.array([session.effector_in_base[r].rotation for r in readings])
        agree = _agreeing(board[kept], effector, may_turn)
        if best is None or agree.mean() > best[0]:
            moved = [min(r, rows[k]) for k, r in zip(kept, readings) if r != rows[k]]
            best = (float(agree.mean()), f"{agree.sum()} of {len(kept)} when {cause}", note, min(moved, default=-1) + 1)
    if best is None or best[0] < EXPLAINS or best[0] <= agree_as_read.mean():
        return
    _, explained, note, row = best
    raise SessionError(
        session.folder / "poses.csv",
        f"the arm readings are paired with the wrong images: {agree_as_read.sum()} of {len(rows)} views agree with "
        f"the robot as read, {explained}{f' ({note})' if note else ''}",
        row or None,
    )
