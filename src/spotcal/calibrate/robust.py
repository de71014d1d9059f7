"""Bad-pose rejection, reported pose by pose with the reason (the thesis dropped one by hand).

Each round fits the kept poses by maximum likelihood (`spotcal.calibrate.weighting`, started from
a Cauchy-loss fit so that one wrong reading cannot drag the start), whitens every pose's residuals
with its own covariance, and compares the largest pose statistic ‖w_i‖² with the median pose's.
Whitening makes the poses comparable even when robot noise, whose effect in pixels differs from
pose to pose, dominates; the ratio does not depend on the noise levels, which an outlier
inflates. The limit is the χ²(8) quantile at a per-session false-rejection probability
`FALSE_REJECTION`, over the χ²(8) median. The worst pose beyond it is rejected and the round
repeats.
"""

from __future__ import annotations

import numpy as np
from scipy.special import chdtri, gammaincinv

from ..core.camera import Camera
from ..core.transforms import Transform
from .observations import PoseData
from .refine import Fit, refine
from .weighting import NoiseModel, estimate_noise

FALSE_REJECTION = 1e-3  # per session
MIN_KEPT = 6
DOF = 8  # residuals per pose


def rejection_limit(n_poses: int) -> float:
    """Largest allowed ratio of a pose's whitened squared residuals to the median pose's: the
    chi-square upper quantile over its median, as scipy.stats' chi2.isf and chi2.median compute them
    (scipy.stats itself takes a second to import, in every job that calibrates or plans)."""
    return float(chdtri(DOF, FALSE_REJECTION / n_poses) / (2 * gammaincinv(DOF / 2, 0.5)))


def robust_fit(data: PoseData, camera: Camera, dots_in_plate_m, start: Fit, rounds: int = 3) -> Fit:
    """Cauchy-loss fits with the scale re-taken from the median pose each round, so that a wrong
    reading, which inflates the first scale, loses its pull as the scale shrinks."""
    for _ in range(rounds):
        scale = max(float(np.median(start.pose_rms_px)), 1e-3)
        start = refine(
            data,
            camera,
            dots_in_plate_m,
            start.camera_in_base,
            start.plate_in_effector,
            start.estimate_plate,
            loss="cauchy",
            scale_px=3 * scale,
        )
    return start


def reject_bad_poses(
    data: PoseData,
    camera: Camera,
    dots_in_plate_m,
    camera_in_base: Transform,
    plate_in_effector: Transform,
    estimate_plate: bool,
    pixel_px: float = 0.0,
) -> tuple[np.ndarray, list[dict], Fit, NoiseModel]:
    """Indices of the kept poses, the rejected ``{pose, reason}``, and the ML fit and noise levels on the kept."""
    kept, rejected = np.arange(len(data)), []
    limit = rejection_limit(len(data))
    start = refine(data, camera, dots_in_plate_m, camera_in_base, plate_in_effector, estimate_plate)
    while True:
        used = data.subset(kept)
        start = robust_fit(used, camera, dots_in_plate_m, start)
        fit, noise = estimate_noise(used, camera, dots_in_plate_m, start, pixel_px)
        statistic = np.sum(fit.weighted_residuals**2, axis=1)
        ratio = statistic / float(np.median(statistic))
        worst = int(np.argmax(ratio))
        if ratio[worst] <= limit or len(kept) <= MIN_KEPT:
            return kept, rejected, fit, noise
        rejected.append(
            {
                "pose": int(data.poses[kept[worst]]),
                "reason": f"reprojection rms {fit.pose_rms_px[worst]:.2f} px (median pose "
                f"{np.median(fit.pose_rms_px):.2f} px); weighted residual {ratio[worst]:.0f}x "
                f"the median pose's, limit {limit:.1f}x: wrong robot reading or misdetected dots",
            }
        )
        kept = np.delete(kept, worst)
