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


@lru_cache(maxsize=4)
def _charuco_layout(pattern, square_m, marker_m, dictionary):
    """(square -> marker index map (rows+1, cols+1), marker origins (K, 2) in the target frame, bits (K, n, n))."""
    board = charuco_board(pattern, square_m, marker_m, dictionary)
    origin = charuco_origin_in_board_m(board)[:2]
    corners = np.asarray(board.getObjPoints(), float)[:, :, :2]  # (K, 4, 2), corner 0 first, then clockwise
    ids = np.asarray(board.getIds()).ravel()
    cells = board.getDictionary().markerSize + 2
    bits = np.array([cv2.aruco.generateImageMarker(board.getDictionary(), int(i), cells) > 127 for i in ids])
    squares = np.full((pattern[1] + 1, pattern[0] + 1), -1)
    which = np.floor(corners.mean(axis=1) / square_m).astype(int)
    squares[which[:, 1], which[:, 0]] = np.arange(len(ids))
    return squares, corners[:, 0] - origin, bits


def _circles_paper(target: Target, xy_m: np.ndarray) -> np.ndarray:
    """Dark circles centred on the grid points."""
    cols, rows = target.pattern
    pitch = target.spacing_m
    row = np.clip(np.round(xy_m[..., 1] / pitch), 0, rows - 1)
    shift = row % 2 if target.type == "asymmetric_circles" else 0
    step = 2 if target.type == "asymmetric_circles" else 1
    col = np.clip(np.round((xy_m[..., 0] / pitch - shift) / step), 0, cols - 1)
    centre_x = (step * col + shift) * pitch
    near = np.hypot(xy_m[..., 0] - centre_x, xy_m[..., 1] - row * pitch) <= CIRCLE_DIAMETER * pitch / 2
    return np.where(near, 0.0, 1.0)


def paper(target: Target, xy_m: np.ndarray) -> np.ndarray:
    """1 where the board shows paper at target-frame points (..., 2), 0 where ink."""
    if target.type in ("circles", "asymmetric_circles"):
        return _circles_paper(target, xy_m)
    square = target.square_m
    ix, iy = np.floor(xy_m[..., 0] / square).astype(int), np.floor(xy_m[..., 1] / square).astype(int)
    cols, rows = target.pattern
    on_squares = (ix >= -1) & (ix < cols) & (iy >= -1) & (iy < rows)
    if target.type == "chessboard":
        return np.where(on_squares & ((ix + iy) % 2 == 1), 0.0, 1.0)
    squares, origins, bits = _charuco_layout(target.pattern, target.square_m, target.marker_m, target.dictionary)
    marker = np.where(on_squares, squares[np.clip(iy + 1, 0, rows), np.clip(ix + 1, 0, cols)], -1)
    white = on_squares & (marker >= 0)
    cells = bits.shape[1]
    local = (xy_m - origins[np.maximum(marker, 0)]) / target.marker_m * cells
    col, row = np.floor(local[..., 0]).astype(int), np.floor(local[..., 1]).astype(int)
    in_marker = white & (col >= 0) & (col < cells) & (row >= 0) & (row < cells)
    bit = bits[np.maximum(marker, 0), np.clip(row, 0, cells - 1), np.clip(col, 0, cells - 1)]
    return np.where(~on_squares | (white & (~in_marker | bit)), 1.0, 0.0)


def _box(camera: Camera, target: Target, target_in_camera: Transform) -> tuple[int, int, int, int]:
    outline = project_px(camera, target_in_camera.apply(card_corners_m(target)))
    lo = np.maximum(np.floor(outline.min(axis=0)).astype(int) - 2, 0)
    hi = np.minimum(np.ceil(outline.max(axis=0)).astype(int) + 3, [camera.width, camera.height])
    return int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1])


def _levels(camera: Camera, target: Target, target_in_camera: Transform, u_px, v_px) -> np.ndarray:
    """Grey level (before the lamp) of the board at image points; NaN off the card."""
    xy = scene.intersect_plane(scene.rays(camera, u_px, v_px), target_in_camera)
    corners = card_corners_m(target)
    x, y = xy[..., 0], xy[..., 1]
    on_card = (x >= corners[0, 0]) & (x <= corners[2, 0]) & (y >= corners[0, 1]) & (y <= corners[2, 1])
    # off the card (NaN where no ray meets the plane) the print is looked up at 0 and not used
    return np.where(on_card, BLACK + (WHITE - BLACK) * paper(target, np.where(on_card[..., None], xy, 0.0)), np.nan)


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
    at = _levels(camera, target, target_in_camera, cu, cv)
    quad = np.stack([at[:-1, :-1], at[:-1, 1:], at[1:, :-1], at[1:, 1:]])
    same = np.all(quad == quad[0], axis=0) | np.all(np.isnan(quad), axis=0)
    level, cover = _nan_as_zero(quad[0]), np.isfinite(quad[0]).astype(np.float32)
    rows, cols = np.nonzero(cv2.dilate((~same).astype(np.uint8), np.ones((3, 3), np.uint8)))
    if len(rows):
        offsets = (np.arange(factor) + 0.5) / factor - 0.5
        du, dv = np.meshgrid(offsets, offsets)
        samples = _levels(
            camera, target, target_in_camera, u0 + cols[:, None] + du.ravel(), v0 + rows[:, None] + dv.ravel()
        )
        cover[rows, cols] = np.isfinite(samples).mean(axis=1)
        level[rows, cols] = _nan_as_zero(samples).mean(axis=1)
    layer = image[v0:v1, u0:u1]
    layer *= 1 - cover[..., None]
    layer += np.minimum(level * np.float32(gain), 255.0)[..., None]
