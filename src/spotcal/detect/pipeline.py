"""A session -> frames.csv and detection_poses.csv (docs/outputs.md), with the §4.2 per-pose rule.

Frames are examined per pose in file order. In a calibration session the first ``pic_count`` ok
frames of a pose are used and later ones are ``not_needed``; a pose that reaches ``max_pic``
tried frames without ``pic_count`` good ones is given up, and its ok frames become
``pose_given_up`` so that no later stage uses a pose the thesis would have dropped. A pose whose
frames run out first keeps the good frames it has (offline there is no next photograph).
Static sessions (still plate, Fig. 13-18) use every frame.

Frames are decoded and detected on ``threads`` threads (OpenCV releases the GIL), ahead of the rule's
decisions but only where the rule is sure to look: the results are taken in file order, so
frames.csv is the same on any number of threads.
"""

from __future__ import annotations

import logging
from collections import Counter
from concurrent.futures import Future
from dataclasses import dataclass, field

import cv2
import numpy as np
import pandas as pd

from ..session.frames import frame_problem
from ..session.model import Session
from .frame import FrameResult, detect_frame
from .orientation import upside_down_poses
from .pool import frame_pool

log = logging.getLogger("spotcal.detect")

DOT_COLUMNS = [f"{c}{i}" for i in range(1, 5) for c in ("u", "v")]
SIZE_COLUMNS = [f"size{i}" for i in range(1, 5)]
FRAME_COLUMNS = [
    "frame",
    "pose",
    "file",
    "status",
    *DOT_COLUMNS,
    "uc",
    "vc",
    "uc_mean",
    "vc_mean",
    *SIZE_COLUMNS,
    "regions",
]
POSE_COLUMNS = ["pose", "status", "good_frames", "tried_frames", "reason"]
DECIMALS_PX = 4  # 1e-4 px: far below any centre noise, and stable across platforms


def read_frame(path) -> np.ndarray | None:
    """BGR uint8 image, or None when the file is missing, truncated or not an image."""
    try:
        return cv2.imread(str(path), cv2.IMREAD_COLOR)
    except cv2.error:
        return None


@dataclass
class PoseTally:
    """Frames of one pose under the §4.2 rule (``limit`` False: use every frame)."""

    pic_count: int
    max_pic: int
    limit: bool = True
    good: int = 0
    tried: int = 0
    failures: Counter = field(default_factory=Counter)

    @property
    def closed(self) -> bool:
        return self.limit and (self.good >= self.pic_count or self.tried >= self.max_pic)

    def certain(self) -> int | None:
        """How many of the next frames the rule will certainly examine, whatever they show (None: all)."""
        return min(self.pic_count - self.good, self.max_pic - self.tried) if self.limit else None

    def add(self, status: str) -> None:
        self.tried += 1
        if status == "ok":
            self.good += 1
        else:
            self.failures[status] += 1

    @property
    def given_up(self) -> bool:
        return self.good == 0 or (self.limit and self.tried >= self.max_pic and self.good < self.pic_count)

    def reason(self) -> str:
        worst = ", ".join(f"{s} {n}" for s, n in sorted(self.failures.items(), key=lambda kv: (-kv[1], kv[0])))
        rejected = f"; rejected: {worst}" if worst else ""
        if self.given_up:
            return (
                f"{self.good} good of {self.tried} tried (pic_count {self.pic_count}, max_pic {self.max_pic}){rejected}"
            )
        if self.limit and self.good < self.pic_count:
            return f"only {self.good} good of pic_count {self.pic_count}: no more frames{rejected}"
        return rejected.lstrip("; ")


def frame_row(result: FrameResult) -> dict:
    """The detection columns of frames.csv for one frame (NaN where the step did not get that far)."""
    row = dict.fromkeys(FRAME_COLUMNS[FRAME_COLUMNS.index("status") + 1 :], np.nan)
    row["status"], row["regions"] = result.status, result.regions if result.regions is not None else np.nan
    if result.dots_px is not None:
        row.update(zip(DOT_COLUMNS, result.dots_px.ravel()))
        row["uc"], row["vc"] = result.centre_px
        row["uc_mean"], row["vc_mean"] = result.centre_mean_px
        row.update(zip(SIZE_COLUMNS, result.sizes))
    return row


def detect_session(
    session: Session, every_frame: bool | None = None, threads: int = 1
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Detect every frame a session needs; returns (frames, poses) tables in the output format."""
    limit = session.kind == "calibration" if every_frame is None else not every_frame
    table = session.frames.reset_index(drop=True)
    rows, tallies = [None] * len(table), {}
    with frame_pool(threads) as pool:
        ahead = _Ahead(session, pool)
        groups = list(table.groupby("pose", sort=False))
        for pose, group in groups:
            tallies[int(pose)] = PoseTally(session.capture.pic_count, session.capture.max_pic, limit)
            ahead.submit(group.index[: tallies[int(pose)].certain()])
        for pose, group in groups:
            tally = tallies[int(pose)]
            for k, i in enumerate(group.index):
                if not tally.closed:
                    ahead.submit(group.index[k:][: tally.certain()])
                rows[i] = _frame(table, i, tally, ahead)
            log.info("pose %s: %d good of %d tried", pose, tally.good, tally.tried)
    frames = _frames_table(table, rows)
    flipped = upside_down_poses(session, frames, DOT_COLUMNS)
    for pose, why in flipped.items():
        log.warning("pose %s: %s", pose, why)
        frames.loc[(frames["pose"] == pose) & (frames["status"] == "ok"), "status"] = "upside_down"
    given_up = [p for p, t in tallies.items() if t.given_up]
    frames.loc[frames["pose"].isin(given_up) & (frames["status"] == "ok"), "status"] = "pose_given_up"
    unusable = ~frames["status"].isin(["ok", "pose_given_up"])
    frames.loc[unusable, [*DOT_COLUMNS, "uc", "vc", "uc_mean", "vc_mean", *SIZE_COLUMNS]] = pd.NA
    return frames, _poses_table(tallies, flipped)


class _Ahead:
    """Frames examined on ``pool`` (`frame_pool`; None: each when asked for), each at most once, as
    soon as the rule is sure to need them."""

    def __init__(self, session: Session, pool):
        self.session, self.pool = session, pool
        self.pending: dict[int, Future] = {}

    def submit(self, rows) -> None:
        if self.pool is None:
            return
        for i in rows:
            if i not in self.pending:
                self.pending[i] = self.pool.submit(examine, self.session.frame_path(i), self.session)

    def result(self, i: int) -> FrameResult:
        future = self.pending.pop(i, None)
        return future.result() if future is not None else examine(self.session.frame_path(i), self.session)


def poses_of(frames: pd.DataFrame) -> pd.DataFrame:
    """detection_poses.csv of a session whose frames are all examined (every target but the
    four-dot plate, whose §4.2 rule `detect_session` applies): each pose's frames tallied."""
    tallies: dict[int, PoseTally] = {}
    for pose, status in zip(frames["pose"], frames["status"]):
        tallies.setdefault(int(pose), PoseTally(0, 0, limit=False)).add(status)
    return _poses_table(tallies, {})


def _poses_table(tallies: dict[int, PoseTally], flipped: dict[int, str]) -> pd.DataFrame:
    rows = []
    for pose, tally in sorted(tallies.items()):
        given_up = tally.given_up or pose in flipped
        reason = "; ".join(filter(None, [flipped.get(pose, ""), tally.reason()]))
        rows.append([pose, "given_up" if given_up else "ok", tally.good, tally.tried, reason])
    return pd.DataFrame(rows, columns=POSE_COLUMNS)


def examine(path, session: Session) -> FrameResult:
    """Decode and detect one frame; a file that cannot be used gets the loader's reason.

    The file is checked before it is decoded (`frame_problem` reads only its header and last
    bytes), so that a FIFO, a device or an image of too many pixels is never opened for decoding;
    libjpeg would also decode a truncated JPEG (grey to the bottom) without failing.
    """
    problem = frame_problem(path, session.frame_size)
    image = None if problem else read_frame(path)
    if problem is None and image is None:
        problem = "unreadable", "the image cannot be decoded"
    if problem:
        return FrameResult(*problem)
    return detect_frame(image, session.detection, session.camera, session.plate)


def _frame(table: pd.DataFrame, i: int, tally: PoseTally, ahead: _Ahead) -> dict:
    if tally.closed:
        return {"status": "not_needed"}
    result = ahead.result(i)
    tally.add(result.status)
    if result.status != "ok":
        log.debug("frame %s (%s): %s: %s", table["frame"].iloc[i], table["file"].iloc[i], result.status, result.reason)
    return frame_row(result)


def _frames_table(table: pd.DataFrame, rows: list[dict]) -> pd.DataFrame:
    out = pd.concat([table[["frame", "pose", "file"]], pd.DataFrame(rows, index=table.index)], axis=1)
    out = out.reindex(columns=FRAME_COLUMNS)
    float_cols = [*DOT_COLUMNS, "uc", "vc", "uc_mean", "vc_mean"]
    out[float_cols] = out[float_cols].astype(float).round(DECIMALS_PX)
    out[[*SIZE_COLUMNS, "regions"]] = out[[*SIZE_COLUMNS, "regions"]].astype("Int64")
    return out.sort_values("frame", kind="stable").reset_index(drop=True)
