"""All four dots of every pose (4N points): Levenberg–Marquardt on the reprojection error.

The model maps each dot through the robot reading and ``plate_in_effector`` into the base frame,
then through ``camera_in_base`` and the camera's distortion model into distorted pixels, where the
detector measured it. The parameters are local corrections around a reference pose:
``x = (rotation vector in base, rad; camera position shift in base, m)`` for ``camera_in_base``,
followed, when ``plate_in_effector`` is estimated jointly, by the same six for
``plate_in_effector`` (rotation vector in effector, rad; plate origin shift in effector, m).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.optimize import approx_fprime, least_squares
from scipy.spatial.transform import Rotation

from ..session import Camera
from ..transforms import Transform
from .observations import PoseData

JACOBIAN_STEP = 1e-7  # rad / m: well above rounding, far below any real correction


def perturbed(matrix, x6) -> np.ndarray:
    """``matrix`` with its rotation turned by rotvec x6[:3] (in the parent frame) and shifted by x6[3:]."""
    out = np.array(matrix, dtype=float)
    out[:3, :3] = Rotation.from_rotvec(x6[:3]).as_matrix() @ out[:3, :3]
    out[:3, 3] = out[:3, 3] + x6[3:]
    return out


def local_error(estimate: Transform, reference: Transform) -> np.ndarray:
    """The x6 with ``perturbed(reference, x6) == estimate``: (rotation rad, translation m)."""
    rotation = Rotation.from_matrix(estimate.rotation @ reference.rotation.T).as_rotvec()
    return np.concatenate([rotation, estimate.translation_m - reference.translation_m])


def dots_in_base(effector_in_base, plate_in_effector, dots_in_plate_m) -> np.ndarray:
    """(N, 4, 3) dot positions in the base frame, metres."""
    plate_in_base = np.asarray(effector_in_base) @ np.asarray(plate_in_effector)
    return np.einsum("nij,kj->nki", plate_in_base[:, :3, :3], dots_in_plate_m) + plate_in_base[:, None, :3, 3]


def project(camera_in_base, points_in_base_m, camera: Camera) -> np.ndarray:
    """Distorted pixel positions (..., 2) of base-frame points seen by the camera at ``camera_in_base``."""
    points = np.asarray(points_in_base_m, float)
    base_in_camera = np.linalg.inv(camera_in_base)
    in_camera = points.reshape(-1, 3) @ base_in_camera[:3, :3].T + base_in_camera[:3, 3]
    pixels, _ = cv2.projectPoints(in_camera, np.zeros(3), np.zeros(3), camera.matrix, camera.dist_coeffs)
    return pixels.reshape(*points.shape[:-1], 2)


@dataclass(frozen=True)
class Fit:
    camera_in_base: Transform
    plate_in_effector: Transform
    residuals_px: np.ndarray  # (N, 4, 2) measured minus modelled
    weighted_residuals: np.ndarray  # (N, 8) whitened per pose (= residuals when unweighted)
    weighted_jacobian: np.ndarray | None  # (8N, p) of the whitened model at the solution, local parameters
    estimate_plate: bool
    weights: np.ndarray | None = None  # (N, 8, 8) per-pose whitening, None for plain least squares

    @property
    def rms_px(self) -> float:
        return float(np.sqrt(np.mean(self.residuals_px**2)))

    @property
    def pose_rms_px(self) -> np.ndarray:
        return np.sqrt(np.mean(self.residuals_px**2, axis=(1, 2)))


class Model:
    """Modelled dot pixels of ``data`` as a function of the local parameters around a reference."""

    def __init__(self, data: PoseData, camera: Camera, dots_in_plate_m, camera_in_base: Transform,
                 plate_in_effector: Transform, estimate_plate: bool):
        self.data, self.camera, self.dots = data, camera, np.asarray(dots_in_plate_m, float)
        self.camera_ref, self.plate_ref = camera_in_base, plate_in_effector
        self.estimate_plate = estimate_plate

    @property
    def size(self) -> int:
        return 12 if self.estimate_plate else 6

    def transforms(self, x) -> tuple[Transform, Transform]:
        camera = Transform.from_matrix(perturbed(self.camera_ref.matrix, x[:6]), "camera", "base")
        plate = self.plate_ref
        if self.estimate_plate:
            plate = Transform.from_matrix(perturbed(self.plate_ref.matrix, x[6:12]), "plate", "effector")
        return camera, plate

    def pixels(self, x) -> np.ndarray:
        camera = perturbed(self.camera_ref.matrix, x[:6])
        plate = perturbed(self.plate_ref.matrix, x[6:12]) if self.estimate_plate else self.plate_ref.matrix
        return project(camera, dots_in_base(self.data.effector_in_base, plate, self.dots), self.camera)

    def residuals(self, x) -> np.ndarray:
        return (self.data.dots_px - self.pixels(x)).reshape(-1, 8)

    def jacobian(self, x) -> np.ndarray:
        return approx_fprime(np.asarray(x, float), lambda y: self.pixels(y).ravel(), JACOBIAN_STEP)


def _whiten(weights, per_pose) -> np.ndarray:
    """Apply each pose's (8, 8) whitening to its rows of ``per_pose`` (N, 8) or (N, 8, p)."""
    if weights is None:
        return per_pose
    return np.einsum("nij,nj...->ni...", weights, per_pose)


def refine(data: PoseData, camera: Camera, dots_in_plate_m, camera_in_base: Transform,
           plate_in_effector: Transform, estimate_plate: bool = False, loss: str = "linear",
           scale_px: float = 1.0, weights=None, jacobian: bool = True) -> Fit:
    """Least-squares (``loss='linear'``: Levenberg–Marquardt) fit starting from the given poses.

    ``weights`` (N, 8, 8) whiten each pose's residuals (see `spotcal.calibrate.weighting`). A
    second, re-centred solve makes the reported Jacobian that of the local parameters at the
    solution itself, so its components are rotations/shifts about the estimate.
    """
    model = Model(data, camera, dots_in_plate_m, camera_in_base, plate_in_effector, estimate_plate)
    for _ in range(2 if jacobian else 1):
        solution = least_squares(lambda x: _whiten(weights, model.residuals(x)).ravel(), np.zeros(model.size),
                                 method="lm" if loss == "linear" else "trf", loss=loss, f_scale=scale_px, x_scale=1e-3)
        cam, plate = model.transforms(solution.x)
        model = Model(data, camera, dots_in_plate_m, cam, plate, estimate_plate)
    zero = np.zeros(model.size)
    residuals = model.residuals(zero)
    weighted_jacobian = None
    if jacobian:
        weighted_jacobian = _whiten(weights, model.jacobian(zero).reshape(len(data), 8, -1)).reshape(8 * len(data), -1)
    return Fit(cam, plate, residuals.reshape(-1, 4, 2), _whiten(weights, residuals), weighted_jacobian,
               estimate_plate, weights)
