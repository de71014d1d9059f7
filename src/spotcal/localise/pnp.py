"""The two alternatives to §3.2: OpenCV's IPPE-square PnP and the thesis's Appendix B.

Both give ``plate_in_camera``; the dots then follow as ``plate_in_camera · p_j``.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from ..core.camera import Camera, project_px, undistort_px
from ..core.transforms import quat_to_matrix
from ..session.model import Plate

# IPPE_SQUARE wants the corners at (∓s/2, ±s/2) in the order (-,+), (+,+), (+,-), (-,-).
# The plate frame (Fig. 7) has the dots on its axes, so that square frame is the plate
# turned 45° about z, and its corners are dots 2, 1, 4, 3.
IPPE_ORDER = [1, 0, 3, 2]
PLATE_IN_SQUARE = quat_to_matrix([0.0, 0.0, np.sin(np.radians(45) / 2), np.cos(np.radians(45) / 2)])  # 45° about z


def _square_corners(side_m: float) -> np.ndarray:
    h = side_m / 2
    return np.array([[-h, h, 0], [h, h, 0], [h, -h, 0], [-h, -h, 0]])


def _plate_in_camera(rvec, tvec) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = cv2.Rodrigues(rvec)[0] @ PLATE_IN_SQUARE
    m[:3, 3] = np.ravel(tvec)
    return m


def undistorted_pixels(pixels_px, camera: Camera, undistort: bool = True) -> np.ndarray:
    """(n, 4, 2) distorted image pixels -> ideal pinhole pixels (unchanged if ``undistort`` is False,
    the thesis's own choice)."""
    px = np.asarray(pixels_px, float)
    return undistort_px(camera, px) if undistort else px.copy()


def ippe_square(pixels_px, camera: Camera, side_m: float, undistort: bool = True) -> np.ndarray:
    """cv2.solvePnP(SOLVEPNP_IPPE_SQUARE) per frame: (n, 4, 2) distorted pixels -> (n, 4, 4) plate_in_camera."""
    return np.array([s[0] for s in ippe_square_both(pixels_px, camera, side_m, undistort)]).reshape(-1, 4, 4)


def ippe_square_both(pixels_px, camera: Camera, side_m: float, undistort: bool = True) -> list[list[np.ndarray]]:
    """Both IPPE solutions per frame (the planar two-fold ambiguity), best reprojection first.

    The pixels are undistorted as for §3.2, so both methods see the same ideal points.
    """
    corners = _square_corners(side_m)
    out = []
    for px in undistorted_pixels(pixels_px, camera, undistort):
        image = np.ascontiguousarray(px[IPPE_ORDER]).reshape(4, 1, 2)
        _, rvecs, tvecs, _ = cv2.solvePnPGeneric(corners, image, camera.matrix, None, flags=cv2.SOLVEPNP_IPPE_SQUARE)
        out.append([_plate_in_camera(r, t) for r, t in zip(rvecs, tvecs)])
    return out


def appendix_b(dots_m, side_m: float) -> np.ndarray:
    """Appendix B, eq. 36-39: plate_in_camera straight from the four dots (n, 4, 3), metres.

    t = mean of the dots, r1 = (p1 − p3)/(a√2), r2 = (p2 − p4)/(a√2), r3 = r1 × r2;
    as in the thesis the 3×3 block is not re-orthogonalised.
    """
    p = np.asarray(dots_m, float)
    r1 = (p[:, 0] - p[:, 2]) / (side_m * math.sqrt(2))
    r2 = (p[:, 1] - p[:, 3]) / (side_m * math.sqrt(2))
    m = np.tile(np.eye(4), (len(p), 1, 1))
    m[:, :3, 0], m[:, :3, 1], m[:, :3, 2] = r1, r2, np.cross(r1, r2)
    m[:, :3, 3] = p.mean(axis=1)
    return m


def dots_from_pose(plate_in_camera, dots_in_plate_m) -> np.ndarray:
    """(n, 4, 4) poses and the plate's dots (4, 3) -> dots in the camera frame (n, 4, 3)."""
    t = np.asarray(plate_in_camera, float)
    return np.einsum("nij,kj->nki", t[:, :3, :3], dots_in_plate_m) + t[:, None, :3, 3]


def rotation_error_deg(plate_in_camera, true_plate_in_camera) -> np.ndarray:
    """Angle between estimated and true orientation; a non-rigid block is first projected onto SO(3)."""
    from scipy.spatial.transform import Rotation  # accuracy against truth only: spares localise_dots the import

    est = Rotation.from_matrix(np.asarray(plate_in_camera)[:, :3, :3])
    true = Rotation.from_matrix(np.asarray(true_plate_in_camera)[:, :3, :3])
    return np.degrees((est.inv() * true).magnitude())


def project_dots(plate_in_camera, camera: Camera, side_m: float) -> np.ndarray:
    """Where the dots appear (distorted pixels, (n, 4, 2)) for poses (n, 4, 4): cv2.projectPoints."""
    dots = dots_from_pose(np.asarray(plate_in_camera, float).reshape(-1, 4, 4), Plate(side_m=side_m).dots_in_plate_m)
    return project_px(camera, dots)
