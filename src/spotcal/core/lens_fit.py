"""The intrinsics of one camera from many views of a planar target (`estimate`), and how well a
given camera explains the views (`fit_given`): what the intrinsics stage records, the board
detector uses to number its views and the calibration's plausibility checks test the lens with.

The model is OpenCV's, as `spotcal.core.camera` uses it: fx, fy, cx, cy and the distortion
coefficients session.yaml lets free (``intrinsics: {distortion: [...]}``; by default k1, k2, p1,
p2, k3: three radial terms and the tangential pair, the model most real lenses need and the one
the kuka2 authors fitted; the others are held at 0). No skew (OpenCV has none).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import pandas as pd

from .camera import DISTORTION, Camera, project_px
from .pnp import solve_pnp
from .transforms import Transform

MIN_VIEWS = 3  # a planar target fixes focal lengths and principal point from three views on
_FIX = {"k1": cv2.CALIB_FIX_K1, "k2": cv2.CALIB_FIX_K2, "k3": cv2.CALIB_FIX_K3, "p1": cv2.CALIB_ZERO_TANGENT_DIST}
_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-12)


@dataclass
class Views:
    """The points of each view: ``frames``, ``poses`` (n,), and per view (M_i, 3) target / (M_i, 2) pixels."""

    frames: np.ndarray
    poses: np.ndarray
    object_points_m: list[np.ndarray]
    pixels_px: list[np.ndarray]

    def __len__(self) -> int:
        return len(self.frames)


@dataclass
class Fit:
    """A camera and how well it explains the views: RMS over all points, per view, and 1σ."""

    camera: Camera
    rms_px: float
    per_view_rms_px: np.ndarray
    target_in_camera: list[Transform]
    sigma: dict | None = None  # fx, fy, cx, cy (px) and dist (OpenCV order); None for a given camera


def views_of(points: pd.DataFrame, points_m: np.ndarray) -> Views:
    """points.csv (``frame, pose, point, u, v``) grouped by frame, with each point's target position."""
    frames, poses, objects, pixels = [], [], [], []
    for frame, group in points.groupby("frame", sort=True):
        frames.append(int(frame))
        poses.append(int(group["pose"].iloc[0]))
        objects.append(np.ascontiguousarray(points_m[group["point"].to_numpy(int)], dtype=np.float64))
        pixels.append(np.ascontiguousarray(group[["u", "v"]].to_numpy(float)))
    return Views(np.array(frames, int), np.array(poses, int), objects, pixels)


def calibration_flags(distortion) -> int:
    flags = 0
    for name, flag in _FIX.items():
        if name not in distortion:
            flags |= flag
    return flags


def estimate(views: Views, size: tuple[int, int], distortion=DISTORTION) -> Fit:
    """``cv2.calibrateCameraExtended`` over every view; 1σ from its stdDeviationsIntrinsics (the
    residual variance times the inverse normal matrix: independent, equal pixel noise)."""
    rms, matrix, dist, rvecs, tvecs, sd, _, per_view = cv2.calibrateCameraExtended(
        [p.astype(np.float32) for p in views.object_points_m],
        [p.astype(np.float32) for p in views.pixels_px],
        tuple(int(s) for s in size),
        None,
        None,
        flags=calibration_flags(distortion),
        criteria=_CRITERIA,
    )
    dist = np.asarray(dist, float).ravel()[: len(DISTORTION)]
    camera = Camera(
        int(size[0]),
        int(size[1]),
        *(float(matrix[i, j]) for i, j in ((0, 0), (1, 1), (0, 2), (1, 2))),
        dist=tuple(float(d) + 0.0 for d in dist),
    )
    sd = np.asarray(sd, float).ravel()
    sigma = {"fx": sd[0], "fy": sd[1], "cx": sd[2], "cy": sd[3], "dist": sd[4:9].tolist()}
    poses = [Transform.from_rvec_tvec(r, t, "target", "camera") for r, t in zip(rvecs, tvecs)]
    return Fit(camera, float(rms), np.asarray(per_view, float).ravel(), poses, sigma)


def fit_given(views: Views, camera: Camera) -> Fit:
    """How well a stated camera explains each view: the view's own pose (PnP), then its RMS."""
    poses, squared, counts = [], [], []
    planar = all(np.allclose(p[:, 2], 0) for p in views.object_points_m)
    for objects, pixels in zip(views.object_points_m, views.pixels_px):
        pose = solve_pnp(objects, pixels, camera, "ippe" if planar else "sqpnp", "target")
        residual = project_px(camera, pose.apply(objects)) - pixels
        poses.append(pose)
        squared.append(float(np.sum(residual**2)))
        counts.append(len(objects))
    per_view = np.sqrt(np.array(squared) / np.array(counts))
    return Fit(camera, float(np.sqrt(sum(squared) / sum(counts))), per_view, poses)
