"""The calibration targets of ``spotcal-session/2`` as geometry: where each numbered point sits on the
target, which turns and mirror images map the point set onto itself, and the OpenCV ChArUco board.

Point numbering (docs/session-format.md, "Targets"): point k is row k of `Target.points_m`, in the
target frame, metres. Every grid target has its origin at point 0, x along the first row (towards
point 1), y along the columns, z = x × y into the target, away from a camera that sees its face;
point k = row · cols + col, rows and cols as in OpenCV's ``patternSize`` = (cols, rows).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import cv2
import numpy as np

from ..core.transforms import Transform

IMAGED_BOARDS = ("chessboard", "charuco", "circles", "asymmetric_circles")  # found in images by OpenCV
MOUNT_PARENT = {"eye_to_hand": "effector", "eye_in_hand": "base"}
MOUNT_KEY = {"eye_to_hand": "in_effector", "eye_in_hand": "in_base"}
# what a calibration of each setup finds, named as calibration.json names them (the plate's mount: plate_in_effector)
SENSOR_NAME = {"eye_to_hand": "camera_in_base", "eye_in_hand": "camera_in_effector"}
MOUNT_NAME = {"eye_to_hand": "target_in_effector", "eye_in_hand": "target_in_base"}
_SAME_POINT_M = 1e-9
# The boards as printed (`spotcal target`) and as the simulator draws them
CIRCLE_DIAMETER = 0.5  # of the spacing (of the row spacing for the asymmetric grid)
MARGIN_SQUARES = 0.5  # white card around the printed squares


@dataclass(frozen=True, eq=False)
class Target:
    """What the camera sees, numbered, and how it is mounted.

    ``mount`` is ``target_in_effector`` (eye-to-hand) or ``target_in_base`` (eye-in-hand), child
    frame ``target`` (``plate`` for the four-dot plate): the stated mount, a starting guess unless
    ``mount_known``. ``mount_stated`` False: session.yaml gave none and ``mount`` is the identity,
    a placeholder only. Board parameters are None where the type has none.
    """

    type: str
    points_m: np.ndarray  # (M, 3) target frame, metres; point id k is row k
    mount: Transform
    mount_known: bool
    mount_stated: bool = True
    pattern: tuple[int, int] | None = None  # OpenCV patternSize: (cols, rows) of corners or circles
    square_m: float | None = None  # chessboard, charuco
    marker_m: float | None = None  # charuco
    dictionary: str | None = None  # charuco, e.g. DICT_5X5_100
    legacy: bool = False  # charuco boards drawn by OpenCV before 4.6 (even rows differ)
    spacing_m: float | None = None  # circle grids
    points_file: Path | None = None  # type points: target_points.csv

    @property
    def count(self) -> int:
        return len(self.points_m)

    @property
    def planar(self) -> bool:
        """All points on the target's z = 0 plane (OpenCV's intrinsics estimation needs that)."""
        return bool(np.all(np.abs(self.points_m[:, 2]) < _SAME_POINT_M))

    @property
    def imaged(self) -> bool:
        """A board type that spotcal's detectors find in images (four_dots has its own detector)."""
        return self.type in IMAGED_BOARDS

    @property
    def colour(self) -> bool:
        """Whether detection needs colour frames (only the red and green dots do)."""
        return self.type == "four_dots"


def chessboard_points_m(pattern, square_m: float) -> np.ndarray:
    cols, rows = pattern
    r, c = np.divmod(np.arange(cols * rows), cols)
    return np.column_stack([c * square_m, r * square_m, np.zeros(cols * rows)])


def asymmetric_circles_points_m(pattern, spacing_m: float) -> np.ndarray:
    """OpenCV's asymmetric grid: rows ``spacing_m`` apart, odd rows shifted by ``spacing_m``, circles
    of one row 2 · ``spacing_m`` apart (as OpenCV's calibration sample lays them out)."""
    cols, rows = pattern
    r, c = np.divmod(np.arange(cols * rows), cols)
    return np.column_stack([(2 * c + r % 2) * spacing_m, r * spacing_m, np.zeros(cols * rows)])


def charuco_board(pattern, square_m: float, marker_m: float, dictionary: str, legacy: bool = False):
    """The ``cv2.aruco.CharucoBoard`` of (cols, rows) inner corners: (cols + 1) x (rows + 1) squares."""
    cols, rows = pattern
    board = cv2.aruco.CharucoBoard(
        (cols + 1, rows + 1), square_m, marker_m, cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, dictionary))
    )
    board.setLegacyPattern(legacy)
    return board


def charuco_points_m(board) -> np.ndarray:
    """The board's chessboard corners (id k = row k) moved so that corner 0 is the origin."""
    corners = np.asarray(board.getChessboardCorners(), float).reshape(-1, 3)
    return corners - corners[0]


def charuco_origin_in_board_m(board) -> np.ndarray:
    """Where point 0 lies in OpenCV's board frame (origin at the board's outer corner)."""
    return np.asarray(board.getChessboardCorners(), float).reshape(-1, 3)[0]


def dictionary_size(dictionary: str) -> int:
    return int(cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, dictionary)).bytesList.shape[0])


def known_dictionaries() -> list[str]:
    return sorted(n for n in dir(cv2.aruco) if n.startswith("DICT_") and n == n.upper())


def pitch_m(target: Target) -> float:
    return target.square_m or target.spacing_m


def card_corners_m(target: Target) -> np.ndarray:
    """The board's card outline in the target frame: the pattern and a white margin around it
    (a square's width beyond a chessboard's outer squares; one pitch beyond the outer circles)."""
    lo, hi = target.points_m[:, :2].min(axis=0), target.points_m[:, :2].max(axis=0)
    border = (1 + MARGIN_SQUARES) * pitch_m(target) if target.square_m else 1.2 * pitch_m(target)
    lo, hi = lo - border, hi + border
    return np.array([[lo[0], lo[1], 0], [hi[0], lo[1], 0], [hi[0], hi[1], 0], [lo[0], hi[1], 0]])


def point_symmetries(points_m: np.ndarray) -> dict[str, np.ndarray]:
    """The in-plane turns and mirror images that map a planar point set onto itself, as permutations.

    Keys ``half_turn`` (180° about the centroid), ``quarter_turn`` (90°), ``mirror_x`` (x reflected
    about the centroid), ``mirror_y``; each value maps point k to the point that takes its place.
    A detector can number a target up to these, so each is a numbering the image must rule out.
    Remembered per point set: the detect stage asks once a view (some 0.03 s for 408 points).
    """
    xy = np.ascontiguousarray(points_m[:, :2], float)
    return {name: match.copy() for name, match in _symmetries(xy.tobytes(), len(xy)).items()}


@lru_cache(maxsize=16)
def _symmetries(xy_bytes: bytes, count: int) -> dict[str, np.ndarray]:
    xy = np.frombuffer(xy_bytes, float).reshape(count, 2)
    xy = xy - xy.mean(axis=0)
    moves = {
        "half_turn": -xy,
        "quarter_turn": np.column_stack([-xy[:, 1], xy[:, 0]]),
        "mirror_x": np.column_stack([-xy[:, 0], xy[:, 1]]),
        "mirror_y": np.column_stack([xy[:, 0], -xy[:, 1]]),
    }
    found = {}
    for name, moved in moves.items():
        distance = np.linalg.norm(moved[:, None, :] - xy[None, :, :], axis=-1)
        match = distance.argmin(axis=1)
        if np.all(distance[np.arange(len(xy)), match] < _SAME_POINT_M) and len(set(match)) == len(xy):
            found[name] = match
    return found


def chessboard_colours_break_half_turn(pattern) -> bool:
    """A board of (cols + 1) x (rows + 1) squares turned half a turn swaps black and white iff
    cols + rows is odd: then the colours tell its two ends apart (OpenCV's advice, one count even)."""
    return (pattern[0] + pattern[1]) % 2 == 1


def mount_placeholder(setup: str, child: str = "target") -> Transform:
    return Transform.identity(child, MOUNT_PARENT[setup])
