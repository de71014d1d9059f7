"""The ideal-estimator bound: how well *any* fit could do on this session's geometry and noise.

A Monte-Carlo of the maximum-likelihood fit (`spotcal.calibrate.weighting`, with the true noise
levels) on the true projections: every trial perturbs the true dot pixels with the session's
detection noise (per frame, averaged over the pose's frames) and the true arm poses with the
robot's reading noise, fits, and records the true error. Its RMS is what an estimator without
detection bias, model error or unknown noise levels would reach. With ``noise.floor_px`` set to a
detector's measured per-pose bias the same Monte-Carlo gives the bound for that detector
(`spotcal.calibrate.accuracy` writes both); the same ``seed`` gives both the same draws.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation

from ..core.camera import Camera
from ..core.transforms import Transform
from .observations import DOT_PX, PoseData, pooled_scatter_px
from .refine import local_error, points_in_parent, project
from .weighting import NoiseModel, fit_with_noise, reading_error


def noisy_readings(effector_in_base, noise: NoiseModel, rng) -> np.ndarray:
    """Robot readings: the true poses with a random effector-frame reading error each (`reading_error`)."""
    steps = rng.normal(size=(len(effector_in_base), 6)) * (
        [noise.robot_rotation_rad] * 3 + [noise.robot_translation_m] * 3
    )
    return np.stack([e @ reading_error(s) for e, s in zip(effector_in_base, steps)])


def synthetic_pose_data(
    camera_in_base: Transform,
    effector_in_base,
    plate_in_effector: Transform,
    camera: Camera,
    dots_in_plate_m,
    frames,
    noise: NoiseModel,
    rng,
) -> PoseData:
    """Per-pose observations of a known geometry: true projections plus noise (mean of ``frames``)."""
    effector_in_base = np.asarray(effector_in_base, float)
    frames = np.asarray(frames, int)
    pose_sigma = np.sqrt(noise.pixel_px**2 / frames + noise.floor_px**2)[:, None, None]
    dots = points_in_parent(effector_in_base, plate_in_effector.matrix, dots_in_plate_m)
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


def measured_noise(detected_px, true_px, pose_of_frame, reported_in_base, true_in_base) -> NoiseModel:
    """The session's noise from the truth: within-pose scatter of detected − true dot pixels (a
    per-pose bias is not noise an ideal detector must suffer) and the reading errors
    ``true⁻¹ @ reported`` of the arm poses (effector frame, RMS per axis)."""
    deviation = np.asarray(detected_px, float) - np.asarray(true_px, float)
    pixel = pooled_scatter_px(deviation, pose_of_frame)
    errors = np.array([np.linalg.inv(true) @ reported for reported, true in zip(reported_in_base, true_in_base)])
    rotation = Rotation.from_matrix(errors[:, :3, :3]).as_rotvec()
    return NoiseModel(pixel, 0.0, float(np.sqrt(np.mean(errors[:, :3, 3] ** 2))), float(np.sqrt(np.mean(rotation**2))))


def measured_detection_noise(frames: pd.DataFrame, truth_dots: pd.DataFrame) -> tuple[float, float]:
    """(per-frame scatter, per-pose floor) of detected − true dot pixels, px per coordinate.

    ``frames``: the detect stage's frames.csv; ``truth_dots``: the session's truth_dots.csv. The
    floor is what averaging frames cannot remove: the RMS of each pose's mean deviation less
    the part the frame scatter explains.
    """
    ok = frames[frames["status"] == "ok"]
    truth = truth_dots.set_index("frame").loc[ok["frame"], DOT_PX].to_numpy(float)
    deviation = ok[DOT_PX].to_numpy(float) - truth
    pose = ok["pose"].to_numpy()
    pixel = pooled_scatter_px(deviation, pose)
    by_pose = pd.DataFrame(deviation).groupby(pose)
    excess = by_pose.mean().pow(2).mean(axis=1) - pixel**2 / by_pose.size()
    return pixel, float(np.sqrt(max(float(excess.mean()), 0.0)))


@dataclass(frozen=True)
class Bound:
    trials: int
    translation_rms_mm: float  # RMS of the camera position error norm
    rotation_rms_deg: float  # RMS of the camera rotation error angle
    translation_sigma_mm: np.ndarray  # (3,) per component, base axes
    rotation_sigma_deg: np.ndarray  # (3,) per component, base axes

    def to_dict(self) -> dict:
        return {
            "trials": self.trials,
            "translation_rms_mm": self.translation_rms_mm,
            "rotation_rms_deg": self.rotation_rms_deg,
            "translation_sigma_mm": self.translation_sigma_mm.tolist(),
            "rotation_sigma_deg": self.rotation_sigma_deg.tolist(),
        }


def ideal_bound(
    camera_in_base: Transform,
    effector_in_base,
    plate_in_effector: Transform,
    camera: Camera,
    dots_in_plate_m,
    frames,
    noise: NoiseModel,
    estimate_plate: bool,
    trials: int = 200,
    seed: int = 0,
) -> Bound:
    """Monte-Carlo RMS true error of the ML fit (known noise levels) started at the truth."""
    rng = np.random.default_rng(seed)
    errors = []
    for _ in range(trials):
        data = synthetic_pose_data(
            camera_in_base, effector_in_base, plate_in_effector, camera, dots_in_plate_m, frames, noise, rng
        )
        points = data.points(dots_in_plate_m)
        fit = fit_with_noise(points, camera, camera_in_base, plate_in_effector, estimate_plate, noise)
        errors.append(local_error(fit.sensor, camera_in_base))
    errors = np.array(errors)
    angle_deg = np.degrees(np.linalg.norm(errors[:, :3], axis=1))
    return Bound(
        trials,
        float(np.sqrt(np.mean(np.sum(errors[:, 3:] ** 2, axis=1)))) * 1e3,
        float(np.sqrt(np.mean(angle_deg**2))),
        np.sqrt(np.mean(errors[:, 3:] ** 2, axis=0)) * 1e3,
        np.degrees(np.sqrt(np.mean(errors[:, :3] ** 2, axis=0))),
    )
