"""Geometry of the four dots through the session's camera: square fit and centre.

Everything here works on undistorted (ideal) pixels, `spotcal.core.camera.undistort_px`.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..core.camera import Camera
from ..session.model import Plate


@dataclass(frozen=True)
class SquareFit:
    """IPPE pose of the plate (``plate_in_camera``, metres), the worst reprojection residual (px)
    and the undistorted dots it was fitted to."""

    plate_in_camera: np.ndarray
    residual_px: float
    dots_undistorted_px: np.ndarray


def fit_square(dots_undistorted_px: np.ndarray, camera: Camera, plate: Plate) -> SquareFit:
    """Pose of a square of side a whose numbered corners 1..4 are the given undistorted points."""
    obj = plate.dots_in_plate_m
    img = np.ascontiguousarray(dots_undistorted_px, dtype=np.float64).reshape(-1, 1, 2)
    ok, rvec, tvec = cv2.solvePnP(obj, img, camera.matrix, None, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        return SquareFit(np.eye(4), float("inf"), img.reshape(-1, 2))
    proj, _ = cv2.projectPoints(obj, rvec, tvec, camera.matrix, None)
    residual = float(np.linalg.norm(proj.reshape(-1, 2) - img.reshape(-1, 2), axis=1).max())
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = cv2.Rodrigues(rvec)[0], tvec.ravel()
    return SquareFit(pose, residual, img.reshape(-1, 2))


def diagonal_intersection_px(dots_px: np.ndarray) -> np.ndarray:
    """Where diagonals 1-3 and 2-4 cross: the image of the square's centre (exact under perspective)."""
    h = np.column_stack([np.asarray(dots_px, float), np.ones(4)])
    point = np.cross(np.cross(h[0], h[2]), np.cross(h[1], h[3]))
    return point[:2] / point[2]
