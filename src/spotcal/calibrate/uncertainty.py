"""1σ of the sensor pose (camera_in_base or camera_in_effector): three rotation and three translation components.

Components are the local parameters of `spotcal.calibrate.refine`: a small rotation vector about
the sensor's parent axes (reported in degrees) applied on the left of the estimate's rotation,
and the shift of the camera position in the parent's coordinates (reported in millimetres).
Covariances are 6×6 (or 12×12 with the mount) in the order (rx, ry, rz in rad, tx, ty, tz in m).
"""

from __future__ import annotations

import numpy as np

from ..core.camera import Camera
from ..core.transforms import Transform
from .points import PointData
from .refine import Fit, Linearised, Model, local_error
from .weighting import NoiseModel, pose_whitening, robot_jacobians


def covariance(fit: Fit) -> np.ndarray:
    """Cluster-robust (per pose) sandwich covariance, leverage-corrected (CR3, jackknife-like).

    Robot reading noise moves the points of a pose together, so residuals are correlated
    within a pose and the textbook s²(JᵀJ)⁻¹ is too small (about half the true spread in the
    simulations of benchmarks/calibrate.py); treating each pose's residuals as one block
    measured noise sample keeps that correlation. The leverage correction (I − H_ii)⁻¹ undoes the
    shrinkage of residuals at poses that pull the fit, which matters with ~17 poses. Unobserved
    rows are zero in both and drop out.
    """
    return sandwich(fit.weighted_jacobian, fit.weighted_residuals)


def sandwich(jac, residuals) -> np.ndarray:
    """`covariance` of whitened residuals (N, D) and their Jacobian (N, D, p), grouped by pose."""
    information, scores = _corrected_scores(jac, residuals)
    bread = np.linalg.inv(information.sum(axis=0))
    return bread @ np.einsum("ni,nk->ik", scores, scores) @ bread


def _corrected_scores(jac, residuals) -> tuple[np.ndarray, np.ndarray]:
    """Each pose's information H_i = J_iᵀJ_i (N, p, p) and leverage-corrected score J_iᵀ(I − J_i A⁻¹ J_iᵀ)⁻¹ r_i
    (N, p), A = Σ H_i: by Woodbury A (A − H_i)⁻¹ J_iᵀ r_i, p × p where the pose's rows are hundreds."""
    transposed = np.swapaxes(jac, 1, 2)
    information = transposed @ jac
    total = information.sum(axis=0)
    scores = np.linalg.solve(total - information, (transposed @ residuals[..., None]))[..., 0] @ total.T
    return information, scores


def sigma_components(cov) -> dict:
    """1σ of the first six local parameters of a covariance: rotation (deg), translation (mm)."""
    sigma = np.sqrt(np.diag(np.asarray(cov))[:6])
    return {"rotation_deg": np.degrees(sigma[:3]), "translation_mm": sigma[3:] * 1e3}


def bootstrap(data: PointData, camera: Camera, fit: Fit, samples: int = 200, seed: int = 0) -> dict:
    """1σ from refitting on poses resampled with replacement (a check of the Jacobian's 1σ), each
    refit one Gauss–Newton step from ``fit`` with its own whitening (`refine.Linearised`)."""
    rng = np.random.default_rng(seed)
    linearised = Linearised.at(fit, data, camera, fit.weights)
    errors = []
    for _ in range(samples):
        pick = rng.integers(0, len(data), len(data))
        if len(np.unique(pick)) < 4:
            continue
        errors.append(linearised.step(np.bincount(pick, minlength=len(data)))[:6])
    spread = np.std(np.array(errors), axis=0, ddof=1) if len(errors) > 1 else np.full(6, np.nan)
    return {"samples": len(errors), "rotation_deg": np.degrees(spread[:3]), "translation_mm": spread[3:] * 1e3}


def poses_only(effector_in_base, frames, target_points_m, setup: str = "eye_to_hand") -> PointData:
    """PointData of arm poses and frame counts with every point seen: what a model's Jacobians need."""
    e = np.asarray(effector_in_base, float).reshape(-1, 4, 4)
    points = np.asarray(target_points_m, float)
    n = len(e)
    return PointData(
        np.arange(n),
        e,
        np.zeros((n, len(points), 2)),
        np.broadcast_to(np.asarray(frames, int), (n,)).copy(),
        points,
        setup,
    )


def pose_information(
    effector_in_base,
    frames,
    sensor: Transform,
    mount: Transform,
    camera: Camera,
    target_points_m,
    noise: NoiseModel,
    estimate_mount: bool = False,
    setup: str = "eye_to_hand",
) -> np.ndarray:
    """(N, p, p) Fisher information each arm pose adds, p = 6 (12 with the mount); rad and m.

    Per pose i the target points' pixel coordinates have the derivative J_i with respect to the
    local parameters and the covariance Σ_i of the noise model (`spotcal.calibrate.weighting`:
    detection averaged over the pose's ``frames``, a per-pose floor, the robot's reading error);
    the pose adds J_iᵀ Σ_i⁻¹ J_i and independent poses add up. Summed and inverted
    (`camera_covariance`) it is the Cramér–Rao bound of the ML fit: what the pose planner minimises.
    """
    data = poses_only(effector_in_base, frames, target_points_m, setup)
    return data_information(data, sensor, mount, camera, noise, estimate_mount)


def data_information(
    data: PointData,
    sensor: Transform,
    mount: Transform,
    camera: Camera,
    noise: NoiseModel,
    estimate_mount: bool,
    arm=None,
) -> np.ndarray:
    """`pose_information` of the poses of ``data`` with only the points it has seen (finite pixels;
    their values are not used): a pose showing part of a board adds the information of that part.
    With ``arm`` (`arm.ArmCorrection`, the calibration's arm error model) its parameters follow the
    sensor's and the mount's, as in the fit (`refine.Model`), so the sensor's block of the inverse
    is the sensor's uncertainty with the arm's error estimated too."""
    if not len(data):
        size = (12 if estimate_mount else 6) + (0 if arm is None else arm.size)
        return np.zeros((0, size, size))
    model = Model(data, camera, sensor, mount, estimate_mount, arm=arm)
    robot = robot_jacobians(data if arm is None else arm.apply(data), camera, sensor, mount)
    whitened = pose_whitening(robot, data.frames, noise, model.mask, model.kinds).whiten(
        model.jacobian(model.size * [0.0])
    )
    return np.einsum("nji,njk->nik", whitened, whitened)


def camera_covariance(information) -> np.ndarray:
    """Covariance(s) of the sensor's six local parameters from total information (..., p, p)."""
    return np.linalg.inv(information)[..., :6, :6]


REGION = 0.68  # the predicted region whose share of held-out points is checked
REGION_CHI2 = float(-2 * np.log(1 - REGION))  # χ²(2) quantile: a point's 2-D Mahalanobis limit
COVERAGE_RANGE = (0.55, 0.80)  # a share outside says the 1σ is wrong (twenty poses give ±0.05 or so)


def without_each_pose(fit: Fit) -> np.ndarray:
    """(N, p, p) the cluster-robust sandwich (`covariance`) of the fit on all poses but one, each:
    the bread without pose i's information, the meat without its leverage-corrected score."""
    information, scores = _corrected_scores(fit.weighted_jacobian, fit.weighted_residuals)
    meat = np.einsum("ni,nk->ik", scores, scores)
    breads = np.linalg.inv(information.sum(axis=0) - information)
    return breads @ (meat - np.einsum("ni,nk->nik", scores, scores)) @ breads


def held_out_mahalanobis(data: PointData, camera: Camera, fit: Fit, noise: NoiseModel, held_out) -> np.ndarray:
    """Each held-out point's squared Mahalanobis distance (2-D) of its leave-one-pose-out error
    (``held_out``: `validation.leave_one_out`'s table, ``du_px, dv_px``) under what the fit
    predicts for it: the calibration's covariance without that pose (`without_each_pose`)
    through the point's pixel derivatives, plus the noise model's detection and reading-error
    covariance of the point (`weighting`)."""
    corrected = data if fit.arm is None else fit.arm.apply(data)
    model = Model(data, camera, fit.sensor, fit.mount, fit.estimate_mount, fit.depth, fit.arm)
    jac = model.jacobian(np.zeros(model.size))[:, : 2 * data.points]
    robot = robot_jacobians(corrected, camera, fit.sensor, fit.mount)[:, : 2 * data.points]
    levels = np.square([noise.robot_rotation_rad] * 3 + [noise.robot_translation_m] * 3)
    detection = noise.pixel_px**2 / np.asarray(data.frames, float) + noise.floor_px**2
    calibration = without_each_pose(fit)
    index = np.searchsorted(data.poses, held_out["pose"].to_numpy())
    point = held_out["point"].to_numpy()
    rows = np.stack([2 * point, 2 * point + 1], axis=1)
    j = jac[index[:, None], rows]  # (K, 2, p)
    r = robot[index[:, None], rows]  # (K, 2, 6)
    predicted = j @ calibration[index] @ np.swapaxes(j, 1, 2) + (r * levels) @ np.swapaxes(r, 1, 2)
    predicted = predicted + detection[index, None, None] * np.eye(2)
    error = held_out[["du_px", "dv_px"]].to_numpy()
    return np.einsum("ki,ki->k", error, np.linalg.solve(predicted, error[..., None])[..., 0])


WIDE = 0.95  # a second region, which tells heavy tails from a 1σ too large


def coverage(mahalanobis, factor: float = 1.0, region: float = REGION) -> float:
    """The share of held-out points inside the predicted ``region`` (its covariance × ``factor``²)."""
    return float(np.mean(np.asarray(mahalanobis) <= -2 * np.log(1 - region) * factor**2))


def growth_factor(mahalanobis) -> float:
    """The factor a 1σ grows by: `coverage_factor` where fewer held-out points than `COVERAGE_RANGE`
    allows fall inside the predicted region, else 1 (a cautious 1σ is left as it is)."""
    return max(1.0, coverage_factor(mahalanobis)) if coverage(mahalanobis) < COVERAGE_RANGE[0] else 1.0


def coverage_factor(mahalanobis) -> float:
    """The factor the predicted covariance's square root needs for `REGION` of the points to fall inside."""
    return float(np.sqrt(np.quantile(mahalanobis, REGION) / REGION_CHI2))


def covering(cov, estimate: Transform, others) -> tuple[np.ndarray, list[dict]]:
    """``cov`` with its sensor components grown to cover estimators that predict the held-out
    poses as well (``others``: (name, sensor Transform, its covariance)) where they disagree by
    more than both 1σ together: σ_k → √(σ_k² + d_k²), d_k the disagreement (correlations kept);
    and what was grown, by whom."""
    sigma = np.sqrt(np.diag(cov)[:6])
    grown, notes = sigma.copy(), []
    for name, sensor, other in others:
        difference = local_error(sensor, estimate)
        beyond = np.abs(difference) > np.hypot(sigma, np.sqrt(np.diag(other)[:6]))
        if beyond.any():
            grown = np.where(beyond, np.maximum(grown, np.hypot(sigma, difference)), grown)
            notes.append(
                {
                    "estimator": name,
                    "components": [c for c, b in zip(("rx", "ry", "rz", "tx", "ty", "tz"), beyond) if b],
                    "difference": {"rotation_deg": np.degrees(difference[:3]), "translation_mm": difference[3:] * 1e3},
                }
            )
    scale = np.ones(len(cov))
    scale[:6] = grown / sigma
    return cov * np.outer(scale, scale), notes
