"""The camera: pinhole intrinsics with OpenCV's distortion, and the one lens model every stage uses.

Pixels are (u, v) = (column, row) with the origin at the centre of the top-left pixel, as in
OpenCV. *Distorted* pixels are where a point appears in the image; *ideal* pixels are where a
pinhole camera with the same K would put it; a *ray* is (x/z, y/z, 1), the ideal pixel with K taken
out. Projection is `cv2.projectPoints`; its inverse, `cv2.undistortPoints`, iterates,
always with `UNDISTORT_CRITERIA`.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

# OpenCV stops after a fixed 5 iterations by default, which leaves ~0.05 mm at 1 m on the
# thesis's lens; its EPS test compares the re-projected point with the measured one in pixels.
UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 50, 1e-12)
DISTORTION = ("k1", "k2", "p1", "p2", "k3")  # OpenCV's order; what the intrinsics estimate by default


@dataclass(frozen=True)
class Camera:
    """Pinhole intrinsics in pixels; ``dist`` in OpenCV order k1, k2, p1, p2, k3."""

    width: int = 768
    height: int = 576
    fx: float = 1090.50896
    fy: float = 1128.92073
    cx: float = 416.23124
    cy: float = 207.41472
    dist: tuple[float, ...] = (-0.12960, 0.35864, -0.02006, -0.01716, 0.0)

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])

    @property
    def dist_coeffs(self) -> np.ndarray:
        return np.asarray(self.dist, dtype=float)


def project_px(camera: Camera, points_in_camera_m) -> np.ndarray:
    """Distorted pixels (..., 2) of points (..., 3) given in the camera frame, metres."""
    return project_px_jacobian(camera, points_in_camera_m)[0]


def project_px_jacobian(camera: Camera, points_in_camera_m) -> tuple[np.ndarray, np.ndarray]:
    """`project_px` of points (..., 3) and its derivative (..., 2, 3), px per m: projectPoints' own
    derivative with respect to its translation, which at the identity pose is the points'. (OpenCV's
    Python binding computes the derivatives at every call, asked for or not.)"""
    points = np.asarray(points_in_camera_m, float)
    flat = np.ascontiguousarray(points.reshape(-1, 1, 3))
    if not len(flat):
        return np.zeros((*points.shape[:-1], 2)), np.zeros((*points.shape[:-1], 2, 3))
    px, jacobian = cv2.projectPoints(flat, np.zeros(3), np.zeros(3), camera.matrix, camera.dist_coeffs)
    return px.reshape(*points.shape[:-1], 2), jacobian[:, 3:6].reshape(*points.shape[:-1], 2, 3)


def undistort_px(camera: Camera, pixels_px) -> np.ndarray:
    """Distorted pixels (..., 2) -> ideal pinhole pixels (..., 2) of the same camera matrix."""
    px = np.asarray(pixels_px, float)
    flat = np.ascontiguousarray(px.reshape(-1, 1, 2))
    if not len(flat):
        return px.copy()
    ideal = cv2.undistortPoints(flat, camera.matrix, camera.dist_coeffs, P=camera.matrix, criteria=UNDISTORT_CRITERIA)
    return ideal.reshape(px.shape)


def distort_px(camera: Camera, ideal_px) -> np.ndarray:
    """Ideal pinhole pixels (..., 2) -> where the lens puts them in the image (..., 2)."""
    return project_px(camera, pinhole_rays(camera, ideal_px))


def pinhole_rays(camera: Camera, ideal_px) -> np.ndarray:
    """Eq. 8-9, 13: p̃ = [(u − cx)/fx, (v − cy)/fy, 1] of ideal pixels (..., 2) -> (..., 3)."""
    px = np.asarray(ideal_px, float)
    x = (px[..., 0] - camera.cx) / camera.fx
    y = (px[..., 1] - camera.cy) / camera.fy
    return np.stack([x, y, np.ones_like(x)], axis=-1)


def rays(camera: Camera, pixels_px) -> np.ndarray:
    """Viewing rays (..., 3) with z = 1 through distorted pixels (..., 2): (x/z, y/z, 1) in the camera frame."""
    return pinhole_rays(camera, undistort_px(camera, pixels_px))
