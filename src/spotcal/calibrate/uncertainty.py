"""1σ of camera_in_base: three rotation and three translation components.

Components are the local parameters of `spotcal.calibrate.refine`: a small rotation vector about
the base axes (reported in degrees) applied on the left of the estimate's rotation, and the shift
of the camera position in base coordinates (reported in millimetres). Covariances are 6×6 (or
12×12 with ``plate_in_effector``) in the order (rx, ry, rz in rad, tx, ty, tz in m).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import approx_fprime

from ..session import Camera
from ..transforms import Transform
from .observations import PoseData
from .refine import JACOBIAN_STEP, Fit, local_error, perturbed, project, refine
from .weighting import NoiseModel, pose_covariances, robot_jacobians, whitening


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


def bootstrap(data: PoseData, camera: Camera, dots_in_plate_m, fit: Fit, samples: int = 200,
              seed: int = 0) -> dict:
    """1σ from refitting on poses resampled with replacement (a check of the Jacobian's 1σ)."""
    rng = np.random.default_rng(seed)
    errors = []
    for _ in range(samples):
        pick = np.sort(rng.integers(0, len(data), len(data)))
        if len(np.unique(pick)) < 4:
            continue
        weights = None if fit.weights is None else fit.weights[pick]
        again = refine(data.subset(pick), camera, dots_in_plate_m, fit.camera_in_base, fit.plate_in_effector,
                       fit.estimate_plate, weights=weights, jacobian=False)
        errors.append(local_error(again.camera_in_base, fit.camera_in_base))
    spread = np.std(np.array(errors), axis=0, ddof=1) if len(errors) > 1 else np.full(6, np.nan)
    return {"samples": len(errors), "rotation_deg": np.degrees(spread[:3]), "translation_mm": spread[3:] * 1e3}


def predicted_covariance(plate_points_in_base_per_pose, camera_in_base: Transform, camera: Camera,
                         pixel_sigma_px: float, frames_per_pose=1, robot_translation_m: float = 0.0,
                         robot_rotation_rad: float = 0.0) -> np.ndarray:
    """Predicted 6×6 covariance of camera_in_base (local parameters, see module doc) for a set of poses.

    ``plate_points_in_base_per_pose``: (N, K, 3) points seen at each pose (e.g. the four dots),
    metres, base frame; ``pixel_sigma_px``: detection noise per frame and coordinate;
    ``frames_per_pose``: frames averaged per pose (scalar or (N,)); ``robot_*``: the reading noise
    (per axis, 1σ; rotation about the base origin) of `spotcal.calibrate.weighting`. This is the
    Cramér–Rao bound of the ML fit with ``plate_in_effector`` known: (Σ_i J_iᵀ Σ_i⁻¹ J_i)⁻¹.
    """
    points = np.asarray(plate_points_in_base_per_pose, float)
    reference = camera_in_base.matrix
    jac = approx_fprime(np.zeros(6), lambda x: project(perturbed(reference, x), points, camera).ravel(), JACOBIAN_STEP)
    noise = NoiseModel(pixel_sigma_px, 0.0, robot_translation_m, robot_rotation_rad)
    covariances = pose_covariances(robot_jacobians(points, camera, camera_in_base), frames_per_pose, noise)
    weighted = np.einsum("nij,njp->nip", whitening(covariances), jac.reshape(len(points), -1, 6)).reshape(-1, 6)
    return np.linalg.inv(weighted.T @ weighted)
