"""The one PnP: the pose of a target in the camera from its points and their distorted pixels.

`solve_pnp` runs OpenCV's ``cv2.solvePnP`` with the method chosen by name (``"ippe"`` for a planar
target, ``"sqpnp"`` for any, valid from three points), then, unless asked not to, its
Levenberg–Marquardt refinement ``cv2.solvePnPRefineLM``, and returns what solvePnP returns: the
pose of the points' frame in the camera frame. Its inputs are checked first, so that too few
points, mismatched counts or non-finite values are a ValueError saying which, never OpenCV's error.
"""

from __future__ import annotations

import cv2
import numpy as np

from .camera import Camera
from .transforms import Transform

METHODS = {"ippe": cv2.SOLVEPNP_IPPE, "sqpnp": cv2.SOLVEPNP_SQPNP}
MIN_POINTS = {"ippe": 4, "sqpnp": 3}  # OpenCV's own minimum for each


def solve_pnp(points_m, pixels_px, camera: Camera, method: str, frame: str, refine: bool = True) -> Transform:
    """``<frame>_in_camera`` from points (N, 3) in ``frame`` (metres) seen at ``pixels_px`` (N, 2).

    ValueError for an unknown method, too few points, point and pixel counts that differ, a
    non-finite value, or no pose found.
    """
    if method not in METHODS:
        raise ValueError(f"unknown PnP method {method!r}; known: {', '.join(METHODS)}")
    obj = np.ascontiguousarray(points_m, dtype=float).reshape(-1, 1, 3)
    img = np.ascontiguousarray(pixels_px, dtype=float).reshape(-1, 1, 2)
    if len(obj) != len(img):
        raise ValueError(f"PnP: {len(obj)} points but {len(img)} pixels")
    if len(obj) < MIN_POINTS[method]:
        raise ValueError(f"PnP ({method}) needs at least {MIN_POINTS[method]} points, got {len(obj)}")
    if not (np.isfinite(obj).all() and np.isfinite(img).all()):
        raise ValueError("PnP: the points or pixels are not all finite")
    ok, rvec, tvec = cv2.solvePnP(obj, img, camera.matrix, camera.dist_coeffs, flags=METHODS[method])
    if not ok:
        raise ValueError(f"solvePnP ({method}) found no pose of the {frame} for {len(obj)} points")
    if refine:
        rvec, tvec = cv2.solvePnPRefineLM(obj, img, camera.matrix, camera.dist_coeffs, rvec, tvec)
    return Transform.from_rvec_tvec(rvec, tvec.ravel(), frame, "camera")
