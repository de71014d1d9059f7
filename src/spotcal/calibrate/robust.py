"""Bad-pose rejection, reported pose by pose with the reason (the thesis dropped one by hand).

A robust (Cauchy-loss) fit first keeps one wrong robot reading from dragging the solution; then,
one pose at a time, the pose whose reprojection residuals are least compatible with the noise
seen on the others is tested (χ² with 8 degrees of freedom, robust noise scale) and removed if
it fails, and the fit is repeated.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import chi2

from ..session import Camera
from ..transforms import Transform
from .observations import PoseData
from .refine import Fit, refine

FALSE_REJECTION = 1e-4  # per-session probability of rejecting a good pose by the χ² test
MIN_KEPT = 6


def robust_scale_px(residuals_px) -> float:
    """Noise 1σ per coordinate from the median absolute residual (unaffected by a few bad poses)."""
    return float(1.4826 * np.median(np.abs(residuals_px)))


def reject_bad_poses(data: PoseData, camera: Camera, dots_in_plate_m, camera_in_base: Transform,
                     plate_in_effector: Transform, estimate_plate: bool) -> tuple[np.ndarray, list[dict], Fit]:
    """Indices of the kept poses, the rejected ``{pose, reason}`` and the plain least-squares fit on the kept."""
    kept, rejected = np.arange(len(data)), []
    threshold = chi2.isf(FALSE_REJECTION / len(data), df=8)
    fit = refine(data, camera, dots_in_plate_m, camera_in_base, plate_in_effector, estimate_plate)
    while len(kept) > MIN_KEPT:
        scale = max(robust_scale_px(fit.residuals_px), 1e-3)
        fit = refine(data.subset(kept), camera, dots_in_plate_m, fit.camera_in_base, fit.plate_in_effector,
                     estimate_plate, loss="cauchy", scale_px=3 * scale)
        scale = max(robust_scale_px(fit.residuals_px), 1e-3)
        statistic = np.sum(fit.residuals_px**2, axis=(1, 2)) / scale**2
        worst = int(np.argmax(statistic))
        if statistic[worst] <= threshold:
            break
        rejected.append({"pose": int(data.poses[kept[worst]]),
                         "reason": f"reprojection rms {fit.pose_rms_px[worst]:.2f} px against a noise of "
                                   f"{scale:.2f} px per coordinate (chi2 {statistic[worst]:.0f} > {threshold:.0f})"})
        kept = np.delete(kept, worst)
    fit = refine(data.subset(kept), camera, dots_in_plate_m, fit.camera_in_base, fit.plate_in_effector, estimate_plate)
    return kept, rejected, fit
