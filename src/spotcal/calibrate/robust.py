"""Bad-pose rejection, reported pose by pose with the reason (the thesis dropped one by hand).

A robust (Cauchy-loss) fit keeps one wrong robot reading from dragging the solution; then the pose
whose reprojection residuals are largest is tested against the others and removed if it fails,
and the fit repeated. The test compares the pose's sum of squared residuals with the median
pose's: robot reading noise shifts a pose's four dots together, so the 8 residuals of a good pose
can carry as little as 2 independent degrees of freedom, and the limit is the χ²(2) quantile at a
per-session false-rejection probability of `FALSE_REJECTION`, relative to the χ²(2) median.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import chi2

from ..session import Camera
from ..transforms import Transform
from .observations import PoseData
from .refine import Fit, refine

FALSE_REJECTION = 1e-3  # per session, for a good pose under the most correlated noise
MIN_KEPT = 6


def rejection_limit(n_poses: int) -> float:
    """Largest allowed ratio of a pose's squared residuals to the median pose's."""
    return float(chi2.isf(FALSE_REJECTION / n_poses, df=2) / chi2.median(df=2))


def reject_bad_poses(data: PoseData, camera: Camera, dots_in_plate_m, camera_in_base: Transform,
                     plate_in_effector: Transform, estimate_plate: bool) -> tuple[np.ndarray, list[dict], Fit]:
    """Indices of the kept poses, the rejected ``{pose, reason}`` and the plain least-squares fit on the kept."""
    kept, rejected = np.arange(len(data)), []
    limit = rejection_limit(len(data))
    fit = refine(data, camera, dots_in_plate_m, camera_in_base, plate_in_effector, estimate_plate)
    while len(kept) > MIN_KEPT:
        scale = max(float(np.median(fit.pose_rms_px)), 1e-3)
        fit = refine(data.subset(kept), camera, dots_in_plate_m, fit.camera_in_base, fit.plate_in_effector,
                     estimate_plate, loss="cauchy", scale_px=3 * scale)
        squared = fit.pose_rms_px**2
        ratio = squared / max(float(np.median(squared)), 1e-12)
        worst = int(np.argmax(ratio))
        if ratio[worst] <= limit:
            break
        rejected.append({"pose": int(data.poses[kept[worst]]),
                         "reason": f"reprojection rms {fit.pose_rms_px[worst]:.2f} px, {np.sqrt(ratio[worst]):.1f}x "
                                   f"the median pose's {np.sqrt(np.median(squared)):.2f} px "
                                   f"(limit {np.sqrt(limit):.1f}x): wrong robot reading or misdetected dots"})
        kept = np.delete(kept, worst)
    fit = refine(data.subset(kept), camera, dots_in_plate_m, fit.camera_in_base, fit.plate_in_effector, estimate_plate)
    return kept, rejected, fit
