"""1σ of camera_in_base: three rotation and three translation components.

Components are the local parameters of `spotcal.calibrate.refine`: a small rotation vector about
the base axes (reported in degrees) applied on the left of the estimate's rotation, and the shift
of the camera position in base coordinates (reported in millimetres). Covariances are 6×6 (or
12×12 with ``plate_in_effector``) in the order (rx, ry, rz in rad, tx, ty, tz in m).
"""

from __future__ import annotations

import numpy as np

from ..core.camera import Camera
from ..core.transforms import Transform
from .observations import PoseData
from .refine import Fit, Model, local_error, refine
from .weighting import NoiseModel, dot_jacobians, pose_covariances


def covariance(fit: Fit) -> np.ndarray:
    """Cluster-robust (per pose) sandwich covariance, leverage-corrected (CR3, jackknife-like).

    Robot reading noise moves the four dots of a pose together, so residuals are correlated
    within a pose and the textbook s²(JᵀJ)⁻¹ is too small (about half the true spread in the
    simulations of benchmarks/calibrate.py); treating each pose's 8 residuals as one block
    measured noise sample keeps that correlation. The leverage correction (I − H_ii)⁻¹ undoes the
    shrinkage of residuals at poses that pull the fit, which matters with ~17 poses.
    """
    jac = fit.weighted_jacobian.reshape(len(fit.residuals_px), 8, -1)
    residuals = fit.weighted_residuals
    bread = np.linalg.inv(fit.weighted_jacobian.T @ fit.weighted_jacobian)
    meat = np.zeros_like(bread)
    for j, r in zip(jac, residuals):
        corrected = np.linalg.solve(np.eye(8) - j @ bread @ j.T, r)
        score = j.T @ corrected
        meat += np.outer(score, score)
    return bread @ meat @ bread


def sigma_components(cov) -> dict:
    """1σ of camera_in_base from a covariance in local parameters: rotation (deg), translation (mm)."""
    sigma = np.sqrt(np.diag(np.asarray(cov))[:6])
    return {"rotation_deg": np.degrees(sigma[:3]), "translation_mm": sigma[3:] * 1e3}


def bootstrap(data: PoseData, camera: Camera, dots_in_plate_m, fit: Fit, samples: int = 200, seed: int = 0) -> dict:
    """1σ from refitting on poses resampled with replacement (a check of the Jacobian's 1σ)."""
    rng = np.random.default_rng(seed)
    errors = []
    for _ in range(samples):
        pick = np.sort(rng.integers(0, len(data), len(data)))
        if len(np.unique(pick)) < 4:
            continue
        weights = None if fit.weights is None else fit.weights[pick]
        again = refine(
            data.subset(pick),
            camera,
            dots_in_plate_m,
            fit.camera_in_base,
            fit.plate_in_effector,
            fit.estimate_plate,
            weights=weights,
            jacobian=False,
        )
        errors.append(local_error(again.camera_in_base, fit.camera_in_base))
    spread = np.std(np.array(errors), axis=0, ddof=1) if len(errors) > 1 else np.full(6, np.nan)
    return {"samples": len(errors), "rotation_deg": np.degrees(spread[:3]), "translation_mm": spread[3:] * 1e3}


def poses_only(effector_in_base, frames) -> PoseData:
    """PoseData carrying arm poses and frame counts only: what a model of the pixels needs."""
    e = np.asarray(effector_in_base, float).reshape(-1, 4, 4)
    n = len(e)
    return PoseData(
        np.arange(n),
        e,
        np.full((n, 4, 2), np.nan),
        np.full((n, 2), np.nan),
        np.broadcast_to(np.asarray(frames, int), (n,)).copy(),
        np.full((n, 3), np.nan),
        np.full((n, 4, 3), np.nan),
    )


def pose_information(
    effector_in_base,
    frames,
    camera_in_base: Transform,
    plate_in_effector: Transform,
    camera: Camera,
    dots_in_plate_m,
    noise: NoiseModel,
    estimate_plate: bool = False,
) -> np.ndarray:
    """(N, p, p) Fisher information each arm pose adds, p = 6 (12 with plate_in_effector); rad and m.

    Per pose i the four dots' 8 pixel coordinates have the derivative J_i with respect to the local
    parameters and the covariance Σ_i of the noise model (`spotcal.calibrate.weighting`: detection
    averaged over the pose's ``frames``, a per-pose floor, the robot's reading error); the pose adds
    J_iᵀ Σ_i⁻¹ J_i and independent poses add up. Summed and inverted (`camera_covariance`) it is
    the Cramér–Rao bound of the ML fit: what the pose planner minimises.
    """
    data = poses_only(effector_in_base, frames)
    if not len(data):
        size = 12 if estimate_plate else 6
        return np.zeros((0, size, size))
    model = Model(data, camera, dots_in_plate_m, camera_in_base, plate_in_effector, estimate_plate)
    jac = model.jacobian(np.zeros(model.size)).reshape(len(data), 8, model.size)
    robot = dot_jacobians(data.effector_in_base, camera, camera_in_base, plate_in_effector, dots_in_plate_m)
    cov = pose_covariances(robot, data.frames, noise)
    return np.einsum("nji,njk->nik", jac, np.linalg.solve(cov, jac))


def camera_covariance(information) -> np.ndarray:
    """Covariance(s) of camera_in_base's six local parameters from total information (..., p, p)."""
    return np.linalg.inv(information)[..., :6, :6]
