"""Board targets in one frame through OpenCV: chessboard (``findChessboardCornersSB``), ChArUco
(``CharucoDetector``) and circle grids (``findCirclesGrid``), each point numbered as the target's
(`spotcal.session.targets`); `spotcal.detect.numbering` then ties that numbering to the physical
board. Frames are greyscale, 8-bit for the detectors (16-bit frames are scaled down first).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np

from ..session.targets import Target, charuco_board

# The corner detector's searches, tried in turn until one finds the board: the thorough search, then,
# only on a view it misses, the same with the up-sampled sub-pixel refinement (CALIB_CB_ACCURACY, 4x the
# time), which finds some small or blurred boards the first misses; where both find the board the
# refinement does not improve the answer or the leave-one-pose-out error (docs/detection.md).
CHESSBOARD_SEARCHES = (cv2.CALIB_CB_EXHAUSTIVE, cv2.CALIB_CB_EXHAUSTIVE | cv2.CALIB_CB_ACCURACY)
MIN_POINTS = 4  # a view gives a pose only from four points on
# 16-bit frames: scaled so that these percentiles span 0..255 (a few hot pixels do not squash the board)
STRETCH_PERCENTILES = (0.1, 99.9)


@dataclass
class BoardView:
    """One frame's detection: ``status`` "ok" or why not; ``ids`` (N,) and ``pixels_px`` (N, 2)."""

    status: str
    message: str = ""
    ids: np.ndarray | None = None
    pixels_px: np.ndarray | None = None

    @property
    def count(self) -> int:
        return 0 if self.ids is None else len(self.ids)


def read_grey(path) -> np.ndarray | None:
    """The frame as 8-bit grey (colour converted, 16-bit stretched), or None when it cannot be decoded."""
    try:
        image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE | cv2.IMREAD_ANYDEPTH)
    except cv2.error:
        return None
    if image is None or image.dtype == np.uint8:
        return image
    lo, hi = np.percentile(image, STRETCH_PERCENTILES)
    scale = 255.0 / max(float(hi - lo), 1e-12)
    return cv2.convertScaleAbs(image.astype(np.float32), alpha=scale, beta=-lo * scale)


def find_chessboard(grey: np.ndarray, target: Target) -> BoardView:
    for flags in CHESSBOARD_SEARCHES:
        found, corners = cv2.findChessboardCornersSB(grey, target.pattern, flags=flags)
        if found:
            return BoardView("ok", ids=np.arange(target.count), pixels_px=corners.reshape(-1, 2).astype(float))
    cols, rows = target.pattern
    return BoardView("not_found", f"no {cols}x{rows}-corner chessboard found")


@lru_cache(maxsize=8)
def _charuco_detector(pattern, square_m, marker_m, dictionary, legacy):
    return cv2.aruco.CharucoDetector(charuco_board(pattern, square_m, marker_m, dictionary, legacy))


def find_charuco(grey: np.ndarray, target: Target) -> BoardView:
    """ChArUco corners: the ids are the board's own (the markers around each corner name it)."""
    detector = _charuco_detector(target.pattern, target.square_m, target.marker_m, target.dictionary, target.legacy)
    corners, ids, _, marker_ids = detector.detectBoard(grey)
    markers = 0 if marker_ids is None else len(marker_ids)
    if ids is None or len(ids) < MIN_POINTS:
        got = 0 if ids is None else len(ids)
        return BoardView(
            "not_found", f"{got} ChArUco corners from {markers} {target.dictionary} markers; need {MIN_POINTS}"
        )
    ids = ids.ravel().astype(int)
    order = np.argsort(ids)
    return BoardView("ok", ids=ids[order], pixels_px=corners.reshape(-1, 2)[order].astype(float))


def find_circles(grey: np.ndarray, target: Target) -> BoardView:
    """Dark circles on a light board, or (tried second) light circles on a dark one."""
    flags = cv2.CALIB_CB_ASYMMETRIC_GRID if target.type == "asymmetric_circles" else cv2.CALIB_CB_SYMMETRIC_GRID
    for image in (grey, 255 - grey):
        found, centres = cv2.findCirclesGrid(image, target.pattern, flags=flags)
        if found:
            return BoardView("ok", ids=np.arange(target.count), pixels_px=centres.reshape(-1, 2).astype(float))
    cols, rows = target.pattern
    return BoardView("not_found", f"no {cols}x{rows} {target.type.replace('_', ' ')} grid found")


FINDERS = {
    "chessboard": find_chessboard,
    "charuco": find_charuco,
    "circles": find_circles,
    "asymmetric_circles": find_circles,
}


def find_board(grey: np.ndarray, target: Target) -> BoardView:
    return FINDERS[target.type](grey, target)
