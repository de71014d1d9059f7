"""Boards drawn by exact inverse rendering, as the plate is (`render.draw_plate`): every sub-sample's
ray meets the board plane, where the printed pattern is looked up exactly (squares, and for ChArUco
the cells of each marker, from OpenCV's own board layout and marker bits).
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np

from ..core.camera import Camera, project_px
from ..core.transforms import Transform
from ..session.targets import CIRCLE_DIAMETER, Target, card_corners_m, charuco_board, charuco_origin_in_board_m
from . import scene

WHITE, BLACK = 215.0, 18.0  # grey levels of the paper and the ink at the lamp's reference distance
# Edge pixels' sub-samples are looked up this many at a time: the temporaries then stay in the
# processor's cache (a quarter less time than all at once), and each sample's value is the same.
CHUNK_SAMPLES = 2**16


@lru_cache(maxsize=4)
def _charuco_print(pattern, square_m, marker_m, dictionary):
    """The print of a ChArUco board as one table: (paper 1 or ink 0 (squares + 1, cells + 2,
    cells + 2), marker origins x, y (squares + 1,) in the target frame, cells), where squares =
    (rows + 1)(cols + 1).

    Square (ix, iy) (from -1) is entry (iy + 1)(cols + 1) + ix + 1 and the last entry is off the
    squares: paper. A marker's cells are padded with one cell of paper all round, where the white
    square shows between the marker and its edges; a black square is ink all over.
    """
    board = charuco_board(pattern, square_m, marker_m, dictionary)
    corners = np.asarray(board.getObjPoints(), float)[:, :, :2]  # (K, 4, 2), corner 0 first, then clockwise
    marker_origins = corners[:, 0] - charuco_origin_in_board_m(board)[:2]  # in the target frame
    cells = board.getDictionary().markerSize + 2
    ids = np.asarray(board.getIds()).ravel()
    squares = (pattern[1] + 1) * (pattern[0] + 1)
    table = np.zeros((squares + 1, cells + 2, cells + 2))
    table[squares] = 1.0
    square_origins = np.zeros((squares + 1, 2))  # its marker's
    which = np.floor(corners.mean(axis=1) / square_m).astype(int)  # in the board's frame: from 0
    for k, (ix, iy) in enumerate(which):
        square = iy * (pattern[0] + 1) + ix
        bits = cv2.aruco.generateImageMarker(board.getDictionary(), int(ids[k]), cells) > 127
        table[square] = np.pad(bits, 1, constant_values=True)
        square_origins[square] = marker_origins[k]
    return table, square_origins[:, 0].copy(), square_origins[:, 1].copy(), cells


def _charuco_paper(target: Target, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    table, origin_x, origin_y, cells = _charuco_print(
        target.pattern, target.square_m, target.marker_m, target.dictionary
    )
    cols, rows = target.pattern
    ix, iy = np.floor(x_m / target.square_m), np.floor(y_m / target.square_m)
    on_squares = (ix >= -1) & (ix < cols) & (iy >= -1) & (iy < rows)
    square = np.where(on_squares, (iy + 1) * (cols + 1) + (ix + 1), len(table) - 1).astype(np.intp)
    # (x - origin) / marker * cells in this order: a sample on a cell's edge stays on its side
    col = np.clip(np.floor((x_m - origin_x[square]) / target.marker_m * cells), -1, cells).astype(np.intp)
    row = np.clip(np.floor((y_m - origin_y[square]) / target.marker_m * cells), -1, cells).astype(np.intp)
    return table.reshape(-1)[(square * (cells + 2) + row + 1) * (cells + 2) + col + 1]


def _circles_paper(target: Target, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """Dark circles centred on the grid points."""
    cols, rows = target.pattern
    pitch = target.spacing_m
    row = np.clip(np.round(y_m / pitch), 0, rows - 1)
    shift = row % 2 if target.type == "asymmetric_circles" else 0
    step = 2 if target.type == "asymmetric_circles" else 1
    col = np.clip(np.round((x_m / pitch - shift) / step), 0, cols - 1)
    centre_x = (step * col + shift) * pitch
    near = np.hypot(x_m - centre_x, y_m - row * pitch) <= CIRCLE_DIAMETER * pitch / 2
    return np.where(near, 0.0, 1.0)


def _chessboard_paper(target: Target, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    ix, iy = np.floor(x_m / target.square_m).astype(int), np.floor(y_m / target.square_m).astype(int)
    cols, rows = target.pattern
    on_squares = (ix >= -1) & (ix < cols) & (iy >= -1) & (iy < rows)
    return np.where(on_squares & ((ix + iy) % 2 == 1), 0.0, 1.0)


_PAPER = {
    "circles": _circles_paper,
    "asymmetric_circles": _circles_paper,
    "chessboard": _chessboard_paper,
    "charuco": _charuco_paper,
}


def paper(target: Target, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """1 where the board shows paper at target-frame points (x_m, y_m), 0 where ink."""
    return _PAPER[target.type](target, x_m, y_m)


def _box(camera: Camera, target: Target, target_in_camera: Transform) -> tuple[int, int, int, int]:
    outline = project_px(camera, target_in_camera.apply(card_corners_m(target)))
    lo = np.maximum(np.floor(outline.min(axis=0)).astype(int) - 2, 0)
    hi = np.minimum(np.ceil(outline.max(axis=0)).astype(int) + 3, [camera.width, camera.height])
    return int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1])


def _levels(target: Target, target_in_camera: Transform, directions: np.ndarray) -> np.ndarray:
    """Grey level (before the lamp) of the board where rays (..., 3) meet it; NaN off the card."""
    xy = scene.intersect_plane(directions, target_in_camera)
    corners = card_corners_m(target)
    x, y = xy[..., 0], xy[..., 1]
    on_card = (x >= corners[0, 0]) & (x <= corners[2, 0]) & (y >= corners[0, 1]) & (y <= corners[2, 1])
    # off the card (NaN where no ray meets the plane) the print is looked up at 0 and not used
    ink = paper(target, np.where(on_card, x, 0.0), np.where(on_card, y, 0.0))
    return np.where(on_card, BLACK + (WHITE - BLACK) * ink, np.nan)


def _nan_as_zero(levels: np.ndarray) -> np.ndarray:
    """np.nan_to_num of levels (finite or NaN), without its checks for infinities: twice as fast."""
    return np.where(np.isnan(levels), 0.0, levels)


def draw_board(image, camera: Camera, target: Target, target_in_camera: Transform, factor: int, gain: float) -> None:
    """The card and its print over ``image`` (float BGR, in place); ``gain`` scales the paper's brightness.

    A pixel whose four corners see the same thing (one square, one marker cell, or off the card) is
    that, unless a neighbour's corners differ (a region's corner can poke into a pixel between its
    corners, but its edges then cross the neighbours); only the others are sub-sampled ``factor`` x
    ``factor``: the image of sub-sampling every pixel (no feature is under a pixel wide), faster.
    """
    u0, v0, u1, v1 = _box(camera, target, target_in_camera)
    if u1 <= u0 or v1 <= v0:
        return
    cu, cv = np.meshgrid(np.arange(u0, u1 + 1) - 0.5, np.arange(v0, v1 + 1) - 0.5)
    at = _levels(target, target_in_camera, scene.rays(camera, cu, cv))
    quad = np.stack([at[:-1, :-1], at[:-1, 1:], at[1:, :-1], at[1:, 1:]])
    same = np.all(quad == quad[0], axis=0) | np.all(np.isnan(quad), axis=0)
    level, cover = _nan_as_zero(quad[0]), np.isfinite(quad[0]).astype(np.float32)
    rows, cols = np.nonzero(cv2.dilate((~same).astype(np.uint8), np.ones((3, 3), np.uint8)))
    step = max(1, CHUNK_SAMPLES // factor**2)
    for part in (slice(start, start + step) for start in range(0, len(rows), step)):
        at_rows, at_cols = rows[part], cols[part]
        samples = _levels(target, target_in_camera, scene.subpixel_rays(camera, v0 + at_rows, u0 + at_cols, factor))
        cover[at_rows, at_cols] = np.isfinite(samples).mean(axis=1)
        level[at_rows, at_cols] = _nan_as_zero(samples).mean(axis=1)
    layer = image[v0:v1, u0:u1]
    layer *= 1 - cover[..., None]
    layer += np.minimum(level * np.float32(gain), 255.0)[..., None]
