"""Predicted information about camera_in_base that each arm pose adds (Gauss–Newton, Cramér–Rao).

Per pose i, the four dots' 8 pixel coordinates have the derivative J_i (8 × p) with respect to
the calibration's local parameters (`spotcal.calibrate.refine`: camera_in_base, and
plate_in_effector when it is estimated) and the covariance Σ_i of the calibration's noise model
(`spotcal.calibrate.weighting`: detection noise averaged over the pose's frames, a per-pose floor,
and the robot's reading error). The pose adds J_iᵀ Σ_i⁻¹ J_i; independent poses add up.
"""

from __future__ import annotations

import numpy as np

from ..calibrate.observations import PoseData
from ..calibrate.refine import Model
from ..calibrate.uncertainty import sigma_components
from ..calibrate.weighting import NoiseModel, pose_covariances, reading_points, robot_jacobians
from ..session import Camera
from ..sim.options import Options
from ..transforms import Transform

# A non-informative prior (1 rad, 1 m) only keeps the matrix invertible before the 3rd pose.
PRIOR_SIGMA = 1.0


def poses_only(effector_in_base, frames) -> PoseData:
    """PoseData carrying arm poses and frame counts only: what a model of the pixels needs."""
    e = np.asarray(effector_in_base, float).reshape(-1, 4, 4)
    n = len(e)
    return PoseData(np.arange(n), e, np.full((n, 4, 2), np.nan), np.full((n, 2), np.nan),
                    np.broadcast_to(np.asarray(frames, int), (n,)).copy(), np.full((n, 3), np.nan),
                    np.full((n, 4, 3), np.nan))


def pose_information(effector_in_base, frames, camera_in_base: Transform, plate_in_effector: Transform,
                     camera: Camera, dots_in_plate_m, noise: NoiseModel, estimate_plate: bool = False) -> np.ndarray:
    """(N, p, p) information of each pose, p = 6 (12 with plate_in_effector); units rad and m."""
    data = poses_only(effector_in_base, frames)
    if not len(data):
        size = 12 if estimate_plate else 6
        return np.zeros((0, size, size))
    model = Model(data, camera, dots_in_plate_m, camera_in_base, plate_in_effector, estimate_plate)
    jac = model.jacobian(np.zeros(model.size)).reshape(len(data), 8, model.size)
    robot = robot_jacobians(reading_points(data, plate_in_effector, dots_in_plate_m), camera, camera_in_base)
    cov = pose_covariances(robot, data.frames, noise)
    return np.einsum("nji,njk->nik", jac, np.linalg.solve(cov, jac))


def simulator_noise(pixel_px: float, floor_px: float, options: Options | None = None) -> NoiseModel:
    """Detection levels as given, the robot's reading error as the simulator's repeatability."""
    options = options or Options()
    return NoiseModel(pixel_px, floor_px, options.repeatability_m, float(np.radians(options.repeatability_deg)))


def prior_information(size: int) -> np.ndarray:
    return np.eye(size) / PRIOR_SIGMA**2


def camera_covariance(information) -> np.ndarray:
    """Covariance(s) of camera_in_base's six local parameters from total information (..., p, p)."""
    return np.linalg.inv(information)[..., :6, :6]


def predicted_sigma(information) -> dict:
    """1σ of camera_in_base: ``rotation_deg`` (3) and ``translation_mm`` (3), base axes."""
    return sigma_components(camera_covariance(information))
