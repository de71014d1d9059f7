"""Maximum likelihood with both noise sources: dot detection and the robot's pose reading.

The four dots of a pose are measured with detection noise (per frame, ``pixel_px`` per
coordinate, averaged over the pose's frames) plus a per-pose floor that frames do not average
away (``floor_px``: detection bias, settling); the robot reading is wrong by a small transform
in the effector frame, ``reported = true @ error`` with ``error`` a rotation about the effector
origin (``robot_rotation_rad`` per axis) and a shift (``robot_translation_m`` per axis): the
repeatability an arm is specified by at its flange, and the error the simulator's arm makes
(`spotcal.sim.arm.perturb`). A rotation about the base origin instead would move a plate a metre
from the base by the rotation times a metre, a lever the arm's own error does not have.
Linearised, a pose's 8 pixel residuals then have covariance

    Σ_i = (pixel_px² / n_i + floor_px²) I + J_i diag(σ_r², σ_r², σ_r², σ_t², σ_t², σ_t²) J_iᵀ,

J_i the pixels' derivative with respect to the reading error. Whitening each pose with Σ_i⁻¹ᐟ²
gives the weighted least squares that is the ML fit; the three unknown levels (floor and robot)
are estimated by maximising the profile likelihood, ``pixel_px`` comes from the frames' scatter.
The floor and the robot's rotation can both account for a pose's scatter, so the likelihood has a
local optimum with the rotation level at its lower bound and the floor twice the detector's bias;
started from the floor's side alone, Nelder–Mead stopped there in 2 of 50 rendered lab sessions
and 1 of 50 more with exact pixels (docs/calibration.md, "Estimator against its bound"). It is
started from both explanations and keeps the likelier.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import approx_fprime, minimize
from scipy.spatial.transform import Rotation

from ..core.camera import Camera
from .observations import PoseData
from .refine import JACOBIAN_STEP, Fit, Model, dots_in_base, project, refine

LEVEL_BOUNDS = {"floor_px": (1e-4, 20.0), "robot_translation_m": (1e-7, 0.02), "robot_rotation_rad": (1e-7, 0.02)}
SMALL_FLOOR_PX = 1e-3  # below the per-pose bias of any detector measured here (the twin's: 0.006 px)


@dataclass(frozen=True)
class NoiseModel:
    pixel_px: float  # per frame, per coordinate, 1σ
    floor_px: float = 0.0  # per pose, per coordinate, 1σ
    robot_translation_m: float = 0.0  # per axis, 1σ
    robot_rotation_rad: float = 0.0  # per axis, 1σ, about the effector origin

    def to_dict(self) -> dict:
        return asdict(self)


def reading_error(y6) -> np.ndarray:
    """The effector-frame error transform of a robot reading: rotation vector y6[:3], shift y6[3:] (m)."""
    error = np.eye(4)
    error[:3, :3] = Rotation.from_rotvec(y6[:3]).as_matrix()
    error[:3, 3] = y6[3:]
    return error


def robot_jacobians(effector_in_base, points_in_effector_m, camera: Camera, camera_in_base) -> np.ndarray:
    """(N, 2K, 6): each pose's pixels of its K points (metres, effector frame) against the error
    of its own reading (`reading_error`, at the reported ``effector_in_base`` (N, 4, 4)). The same
    error applied to every pose at once moves each pose's pixels by its own derivative only, so
    one finite-difference pass gives them all."""
    effector = np.asarray(effector_in_base, float)
    points = np.asarray(points_in_effector_m, float)

    def pixels(y):
        error = reading_error(y)
        moved = points @ error[:3, :3].T + error[:3, 3]
        in_base = np.einsum("nij,kj->nki", effector[:, :3, :3], moved) + effector[:, None, :3, 3]
        return project(camera_in_base.matrix, in_base, camera).ravel()

    return approx_fprime(np.zeros(6), pixels, JACOBIAN_STEP).reshape(len(effector), -1, 6)


def dot_jacobians(effector_in_base, camera: Camera, camera_in_base, plate_in_effector, dots_in_plate_m) -> np.ndarray:
    """`robot_jacobians` of the plate's dots (N, 8, 6)."""
    dots_in_effector = dots_in_base(np.eye(4)[None], np.asarray(plate_in_effector.matrix), dots_in_plate_m)[0]
    return robot_jacobians(effector_in_base, dots_in_effector, camera, camera_in_base)


def pose_covariances(jacobians, frames, noise: NoiseModel) -> np.ndarray:
    """Σ_i (N, 2K, 2K) of each pose's pixel residuals, px²."""
    robot = np.diag([noise.robot_rotation_rad**2] * 3 + [noise.robot_translation_m**2] * 3)
    pixel = noise.pixel_px**2 / np.broadcast_to(np.asarray(frames, float), jacobians.shape[:1]) + noise.floor_px**2
    return pixel[:, None, None] * np.eye(jacobians.shape[1]) + jacobians @ robot @ np.swapaxes(jacobians, 1, 2)


def whitening(covariances) -> np.ndarray:
    """W_i with W_i Σ_i W_iᵀ = I (inverse Cholesky factors)."""
    return np.linalg.inv(np.linalg.cholesky(covariances))


def _levels(noise: NoiseModel) -> np.ndarray:
    return np.log([np.clip(getattr(noise, k), lo, hi) for k, (lo, hi) in LEVEL_BOUNDS.items()])


def _starting_levels(jacobians, pixel_px: float, rms_px: float) -> list[NoiseModel]:
    """Two explanations of the unweighted fit's scatter ``rms_px``: all of it a per-pose floor,
    or all of it the robot's, half from the rotation and half from the shift (levels that give
    that pixel variance on average over the poses' `dot_jacobians`)."""
    rms_px = max(rms_px, SMALL_FLOOR_PX)
    per_level = np.mean(np.sum(jacobians[..., :3] ** 2, axis=-1)), np.mean(np.sum(jacobians[..., 3:] ** 2, axis=-1))
    rotation, translation = (rms_px / np.sqrt(2 * g) for g in per_level)
    return [NoiseModel(pixel_px, rms_px, 1e-4, 1e-4), NoiseModel(pixel_px, SMALL_FLOOR_PX, translation, rotation)]


def fit_with_noise(
    data: PoseData,
    camera: Camera,
    dots_in_plate_m,
    camera_in_base,
    plate_in_effector,
    estimate_plate: bool,
    noise: NoiseModel,
) -> Fit:
    """The weighted (ML) fit for known noise levels, linearised at the given start."""
    jac = dot_jacobians(data.effector_in_base, camera, camera_in_base, plate_in_effector, dots_in_plate_m)
    weights = whitening(pose_covariances(jac, data.frames, noise))
    return refine(data, camera, dots_in_plate_m, camera_in_base, plate_in_effector, estimate_plate, weights=weights)


def profile_deviance(data: PoseData, camera: Camera, dots_in_plate_m, start: Fit, pixel_px: float):
    """−2 log-likelihood (up to a constant) of the noise levels as a function of their logarithms
    (`LEVEL_BOUNDS` order), the calibration profiled out, and the `NoiseModel` of such levels.

    The weighted fit at each trial level is one Gauss–Newton step from ``start``, the plain fit,
    with the residuals then computed exactly: the two fits differ by ~1e-4 rad and m, where the
    model is linear to far below the detection noise (tests/test_calibrate.py compares it with the
    iterated fit), and one step with one projection replaces Levenberg–Marquardt's iterations at
    each level tried.
    """
    robot = dot_jacobians(data.effector_in_base, camera, start.camera_in_base, start.plate_in_effector, dots_in_plate_m)
    model = Model(data, camera, dots_in_plate_m, start.camera_in_base, start.plate_in_effector, start.estimate_plate)
    pixels = model.jacobian(np.zeros(model.size)).reshape(len(data), 8, model.size)
    residuals = start.residuals_px.reshape(len(data), 8)
    names = list(LEVEL_BOUNDS)

    def noise(log_levels) -> NoiseModel:
        return NoiseModel(pixel_px, **dict(zip(names, np.exp(log_levels))))

    def deviance(log_levels) -> float:
        cov = pose_covariances(robot, data.frames, noise(log_levels))
        weights = whitening(cov)
        weighted = np.einsum("nij,nj->ni", weights, residuals).ravel()
        design = np.einsum("nij,njk->nik", weights, pixels).reshape(weighted.size, -1)
        step = np.linalg.lstsq(design, weighted, rcond=None)[0]
        stepped = np.einsum("nij,nj->ni", weights, model.residuals(step))
        return float(np.sum(stepped**2) + np.sum(np.linalg.slogdet(cov)[1]))

    return deviance, noise, robot


def estimate_noise(
    data: PoseData, camera: Camera, dots_in_plate_m, start: Fit, pixel_px: float
) -> tuple[Fit, NoiseModel]:
    """ML fit with the floor and robot levels chosen by the profile likelihood (``pixel_px`` given)."""
    negative_log_likelihood, model, jac = profile_deviance(data, camera, dots_in_plate_m, start, pixel_px)
    bounds = [tuple(np.log(b)) for b in LEVEL_BOUNDS.values()]
    runs = [
        minimize(
            negative_log_likelihood,
            _levels(initial),
            method="Nelder-Mead",
            bounds=bounds,
            options={"xatol": 0.05, "fatol": 0.01, "maxfev": 400},
        )
        for initial in _starting_levels(jac, pixel_px, start.rms_px)
    ]
    noise = model(min(runs, key=lambda run: run.fun).x)
    return fit_with_noise(
        data, camera, dots_in_plate_m, start.camera_in_base, start.plate_in_effector, start.estimate_plate, noise
    ), noise
