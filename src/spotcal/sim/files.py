"""How the simulator writes a session's frames and poses.csv's rows, for the four-dot and the board
scenarios alike (the files themselves go through `spotcal.session.write.write_session_files`)."""

from __future__ import annotations

from collections import deque
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import cv2
import pandas as pd

# OpenCV's own PNG settings: on frames with the thesis camera's colour noise (the demo's lab and
# still sessions) and on board frames they are 12 % smaller and 2.4x faster to write than level 3
# with the "sub" filter, used before; 7 % larger but 1.9x faster on frames without colour noise
# (docs/simulator.md). The pixels are the same either way.
PNG_PARAMS: list[int] = []


def frame_file(frame: int) -> str:
    return f"frames/{frame:04d}.png"


class FrameWriter:
    """Frames written as PNG on ``threads`` threads while the next ones are rendered: compression is
    about half of a session's time and cv2.imwrite releases the GIL. The bytes are those of writing
    the frames in turn. At most two frames per thread wait, so memory stays a few frames'."""

    def __init__(self, folder: Path, threads: int = 1):
        self.folder = Path(folder)
        self._threads = max(1, int(threads))
        self._waiting: deque = deque()

    def __enter__(self) -> FrameWriter:
        self._pool = ThreadPoolExecutor(self._threads, thread_name_prefix="png")
        return self

    def write(self, frame: int, image) -> None:
        path = self.folder / frame_file(frame)
        self._waiting.append((path, self._pool.submit(cv2.imwrite, str(path), image, PNG_PARAMS)))
        while len(self._waiting) > 2 * self._threads:
            self._check(*self._waiting.popleft())

    def __exit__(self, *exc) -> None:
        self._pool.shutdown(wait=True)
        while self._waiting:
            self._check(*self._waiting.popleft())

    @staticmethod
    def _check(path: Path, written) -> None:
        if not written.result():
            raise OSError(f"{path}: the frame could not be written (disk full or no permission?)")


def matrix(transform) -> list:
    return [[float(round(x, 12)) + 0.0 for x in row] for row in transform.matrix]


def camera_block(camera) -> dict:
    return {**{k: getattr(camera, k) for k in ("width", "height", "fx", "fy", "cx", "cy")}, "dist": list(camera.dist)}


def poses_table(poses, frames_per_pose: int) -> pd.DataFrame:
    """poses.csv: ``frames_per_pose`` rows per pose, with the reported joints (or what a static
    session knows, ``pose.known``)."""
    rows, frame = [], 0
    for pose in poses:
        extra = dict(getattr(pose, "known", {}))
        if pose.q_reported_rad is not None:
            extra = {f"q{j + 1}": float(q) for j, q in enumerate(pose.q_reported_rad)}
        for _ in range(frames_per_pose):
            rows.append({"frame": frame, "pose": pose.pose, "file": frame_file(frame), **extra})
            frame += 1
    return pd.DataFrame(rows)
