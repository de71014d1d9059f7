"""Numbering tied to the physical board, the same in every view (docs/detection.md, "Boards").

A detector numbers a grid only up to the grid's symmetries (`spotcal.session.targets.point_symmetries`):
a mirror image, and for most grids a half turn, number the same points differently, and every
view's own pose fit is equally good with any of them: a wrong numbering shows only when views are
combined through the robot. So, per view:

* **mirror**: the numbering must run right-handed seen from the camera (z = x × y into the board,
  the board's printed face towards the camera); a mirrored one is put right.
* **half turn, chessboard with cols + rows odd**: the colours decide: the square between points
  0, 1, cols and cols + 1 is white (as ``findChessboardCornersSB`` numbers calib.io boards), so
  the board square at point 0's corner is white. A view where the squares do not say so clearly
  (< `COLOUR_AGREEMENT` of them) is refused.
* **ChArUco**: the ids are the markers', physical by construction.

and across views (`consistent_across_views`): the angle between two views' board rotations must
equal the angle between their effector rotations, in both setups (eye-to-hand: R_iᵀR_j = Xᵀ(E_iᵀE_j)X;
eye-in-hand: R_iᵀR_j = Zᵀ(E_i E_jᵀ)Z; conjugates and inverses keep the angle). A view numbered half
a turn off is off by at least 180° − 2θ, θ the largest turn between views, where robot and pose
errors are fractions of a degree. Half-turn symmetric grids (circle grids, chessboards with cols +
rows even) are numbered by this alone, up to which end is point 0 (the same end in every view).
"""

from __future__ import annotations

import cv2
import numpy as np

from ..session.targets import Target, chessboard_colours_break_half_turn, point_symmetries

COLOUR_AGREEMENT = 0.9  # fraction of the squares whose brightness must fit one of the two numberings
TOLERANCE_DEG = 10.0  # median angle mismatch of a view against the others; a half turn gives >= 180° - 2θ
MIN_VIEWS = 3  # with two views one cannot tell which is wrong
HALF_TURN = np.diag([-1.0, -1.0, 1.0])


def _handedness(target: Target, pixels_px: np.ndarray) -> float:
    """Sign of the Jacobian of the board-to-image homography at the points' centroid (+1 right-handed)."""
    xy = target.points_m[:, :2]
    homography, _ = cv2.findHomography(xy, pixels_px, 0)
    if homography is None:
        return 0.0
    centre = xy.mean(axis=0)
    step = np.ptp(xy, axis=0).max() * 1e-3
    probe = np.array([centre, centre + [step, 0], centre + [0, step]])
    mapped = cv2.perspectiveTransform(probe.reshape(-1, 1, 2), homography).reshape(-1, 2)
    du, dv = mapped[1] - mapped[0], mapped[2] - mapped[0]
    return float(np.sign(du[0] * dv[1] - du[1] * dv[0]))


def square_brightness(grey: np.ndarray, pattern, pixels_px: np.ndarray) -> np.ndarray:
    """Mean grey level at the centre of every square between the inner corners, (rows-1, cols-1)."""
    cols, rows = pattern
    grid = pixels_px.reshape(rows, cols, 2)
    centres = (grid[:-1, :-1] + grid[1:, :-1] + grid[:-1, 1:] + grid[1:, 1:]) / 4
    blurred = cv2.blur(grey, (3, 3))
    map_u, map_v = centres[..., 0].astype(np.float32), centres[..., 1].astype(np.float32)
    return cv2.remap(blurred.astype(np.float32), map_u, map_v, cv2.INTER_LINEAR)


def colour_agreement(grey: np.ndarray, pattern, pixels_px: np.ndarray) -> float:
    """Fraction of the squares as bright as the numbering says: 1 when square (0, 0) and every square
    of even parity is white, 0 when the numbering is half a turn off, near 0.5 when no colour shows."""
    values = square_brightness(grey, pattern, pixels_px)
    rows, cols = values.shape
    white = (np.add.outer(np.arange(rows), np.arange(cols)) % 2) == 0
    return float(np.mean((values > np.median(values)) == white))


def fix_view(target: Target, grey: np.ndarray, pixels_px: np.ndarray):
    """(status, message, pixels) of one view with a full grid numbered physically, where the image can
    tell; ``half_turn_open`` when only the robot can (`consistent_across_views`)."""
    if target.type == "charuco":
        return "ok", "", pixels_px
    turns = point_symmetries(target.points_m)
    if _handedness(target, pixels_px) < 0:
        mirror = turns.get("mirror_x", turns.get("mirror_y"))
        if mirror is None:
            return "ambiguous_numbering", "the grid is numbered mirror-wise and has no mirror symmetry", None
        pixels_px = pixels_px[mirror]
    if "half_turn" not in turns:
        return "ok", "", pixels_px
    if target.type != "chessboard" or not chessboard_colours_break_half_turn(target.pattern):
        return "half_turn_open", "", pixels_px
    agree = colour_agreement(grey, target.pattern, pixels_px)
    if agree <= 1 - COLOUR_AGREEMENT:
        return "ok", "", pixels_px[turns["half_turn"]]
    if agree < COLOUR_AGREEMENT:
        return "ambiguous_numbering", f"only {agree:.0%} of the squares tell which end of the board is point 0", None
    return "ok", "", pixels_px


def _angles_deg(rotations: np.ndarray, others: np.ndarray | None = None) -> np.ndarray:
    """Angle of R_iᵀR'_j for every pair, (n, n) degrees; R' = R unless ``others`` are given."""
    others = rotations if others is None else others
    relative = np.einsum("iba,jbc->ijac", rotations, others)
    trace = np.clip((np.trace(relative, axis1=2, axis2=3) - 1) / 2, -1, 1)
    return np.degrees(np.arccos(trace))


def _mismatch(board_rotations, flips, effector_angles) -> np.ndarray:
    turned = np.where(flips[:, None, None], board_rotations @ HALF_TURN, board_rotations)
    return np.abs(_angles_deg(turned) - effector_angles)


def _median_off_diagonal(matrix: np.ndarray) -> np.ndarray:
    n = len(matrix)
    return np.array([np.median(np.delete(matrix[i], i)) for i in range(n)])


def _pairwise_turns(board: np.ndarray, effector_angles: np.ndarray) -> np.ndarray:
    """Which views to turn, from the leading eigenvector of the pairwise verdicts (+1: view j is
    numbered like view i, -1: half a turn apart): a few views with bad robot readings cannot
    outvote the rest, as they could if all were judged against one first view."""
    straight = np.abs(_angles_deg(board) - effector_angles)
    turned = np.abs(_angles_deg(board, board @ HALF_TURN) - effector_angles)
    _, vectors = np.linalg.eigh(np.where(straight <= turned, 1.0, -1.0))
    return vectors[:, -1] < 0


def consistent_across_views(board_rotations, effector_rotations, may_turn: bool):
    """(turn, mismatch_deg) per view: whether to renumber it half a turn, and its median angle
    mismatch against the others afterwards (> `TOLERANCE_DEG`: inconsistent).

    ``board_rotations``: target_in_camera of each view; ``effector_rotations``: effector_in_base of
    its pose; ``may_turn``: the target is half-turn symmetric (else nothing is turned). Turning
    every view together is free; the choice turning the fewest views is returned.
    """
    board = np.asarray(board_rotations, float)
    effector_angles = _angles_deg(np.asarray(effector_rotations, float))
    flips = np.zeros(len(board), bool)
    if may_turn:
        flips = _pairwise_turns(board, effector_angles)
        if flips.sum() * 2 > len(flips):
            flips = ~flips
    return flips, _median_off_diagonal(_mismatch(board, flips, effector_angles))
