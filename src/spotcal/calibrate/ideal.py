"""The ideal-estimator bound: how well *any* fit could do on this session's geometry and noise.

A Monte-Carlo of the maximum-likelihood (reprojection) fit on the true projections: every trial
perturbs the true dot pixels with the session's detection noise (per frame, averaged over the
pose's frames) and the true arm poses with the robot's reading noise, fits, and records the true
error. Its RMS is what an estimator without detection bias or model error would reach.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..session import Camera
from ..transforms import Transform
from .observations import PoseData
from .refine import dots_in_base, local_error, perturbed, project, refine


@dataclass(frozen=True)
class Noise:
    """Detection noise (px, per frame and coordinate) and robot reading noise (per axis, 1σ)."""

    pixel_px: float
    robot_translation_m: np.ndarray  # (3,) in base
    robot_rotation_rad: np.ndarray  # (3,) rotation vector in base


def noisy_readings(effector_in_base, noise: Noise, rng) -> np.ndarray:
    """Robot readings: the true poses turned and shifted by the reading noise."""
    n = len(effector_in_base)
    steps = np.hstack([rng.normal(size=(n, 3)) * noise.robot_rotation_rad,
                       rng.normal(size=(n, 3)) * noise.robot_translation_m])
    return np.stack([perturbed(e, s) for e, s in zip(effector_in_base, steps)])


def synthetic_pose_data(camera_in_base: Transform, effector_in_base, plate_in_effector: Transform,
                        camera: Camera, dots_in_plate_m, frames, noise: Noise, rng) -> PoseData:
    """Per-pose observations of a known geometry: true projections plus noise (mean of ``frames``)."""
    effector_in_base = np.asarray(effector_in_base, float)
    frames = np.asarray(frames, int)
    pose_sigma = noise.pixel_px / np.sqrt(frames)[:, None, None]
    dots = dots_in_base(effector_in_base, plate_in_effector.matrix, dots_in_plate_m)
    centre = dots.mean(axis=1)
    dots_px = project(camera_in_base.matrix, dots, camera) + rng.normal(size=(len(frames), 4, 2)) * pose_sigma
    centre_px = project(camera_in_base.matrix, centre, camera) + rng.normal(size=(len(frames), 2)) * pose_sigma[:, 0]
    base_in_camera = camera_in_base.inverse()
    return PoseData(
        poses=np.arange(len(frames)),
        effector_in_base=noisy_readings(effector_in_base, noise, rng),
        dots_px=dots_px,
        centre_px=centre_px,
        frames=frames,
        centre_in_camera_m=base_in_camera.apply(centre),
        dots_in_camera_m=base_in_camera.apply(dots.reshape(-1, 3)).reshape(-1, 4, 3),
    )


def measured_noise(detected_px, true_px, pose_of_frame, reported_in_base, true_in_base) -> Noise:
    """The session's noise from the truth: within-pose scatter of detected − true dot pixels
    (a per-pose bias is not noise an ideal detector must suffer) and reported − true arm poses."""
    deviation = np.asarray(detected_px, float) - np.asarray(true_px, float)
    pose_of_frame = np.asarray(pose_of_frame)
    centred = [deviation[pose_of_frame == p] - deviation[pose_of_frame == p].mean(axis=0)
               for p in np.unique(pose_of_frame)]
    counts = np.array([len(c) for c in centred])
    dof = max(int((counts - 1).sum()) * deviation[0].size, 1)
    pixel = np.sqrt(sum(float((c**2).sum()) for c in centred) / dof)
    steps = np.array([local_error(Transform.from_matrix(r, "effector", "base"), Transform.from_matrix(t, "effector", "base"))
                      for r, t in zip(reported_in_base, true_in_base)])
    rms = np.sqrt(np.mean(steps**2, axis=0))
    return Noise(float(pixel), rms[3:], rms[:3])


@dataclass(frozen=True)
class Bound:
    trials: int
    translation_rms_mm: float  # RMS of the camera position error norm
    rotation_rms_deg: float  # RMS of the camera rotation error angle
    translation_sigma_mm: np.ndarray  # (3,) per component, base axes
    rotation_sigma_deg: np.ndarray  # (3,) per component, base axes

    def to_dict(self) -> dict:
        return {"trials": self.trials, "translation_rms_mm": self.translation_rms_mm,
                "rotation_rms_deg": self.rotation_rms_deg,
                "translation_sigma_mm": self.translation_sigma_mm.tolist(),
                "rotation_sigma_deg": self.rotation_sigma_deg.tolist()}


def ideal_bound(camera_in_base: Transform, effector_in_base, plate_in_effector: Transform, camera: Camera,
                dots_in_plate_m, frames, noise: Noise, estimate_plate: bool, trials: int = 200,
                seed: int = 0) -> Bound:
    """Monte-Carlo RMS true error of the ML fit started at the truth (its nearest minimum)."""
    rng = np.random.default_rng(seed)
    errors = []
    for _ in range(trials):
        data = synthetic_pose_data(camera_in_base, effector_in_base, plate_in_effector, camera,
                                   dots_in_plate_m, frames, noise, rng)
        fit = refine(data, camera, dots_in_plate_m, camera_in_base, plate_in_effector, estimate_plate)
        errors.append(local_error(fit.camera_in_base, camera_in_base))
    errors = np.array(errors)
    angle_deg = np.degrees(np.linalg.norm(errors[:, :3], axis=1))
    return Bound(trials, float(np.sqrt(np.mean(np.sum(errors[:, 3:] ** 2, axis=1)))) * 1e3,
                 float(np.sqrt(np.mean(angle_deg**2))),
                 np.sqrt(np.mean(errors[:, 3:] ** 2, axis=0)) * 1e3,
                 np.degrees(np.sqrt(np.mean(errors[:, :3] ** 2, axis=0))))
