"""Bad-pose rejection, reported pose by pose with the reason (the thesis dropped one by hand).

Each round fits the kept poses by maximum likelihood (`spotcal.calibrate.weighting`, started from
a Cauchy-loss fit so that one wrong reading cannot drag the start), whitens every pose's residuals
with its own covariance, and compares each pose statistic ‖w_i‖², in units of the χ² median of
its own degrees of freedom d_i (its observed coordinates: a pose with points missing has fewer),
with the median pose's. Whitening makes the poses comparable even when robot noise, whose effect
in pixels differs from pose to pose, dominates; the ratio does not depend on the noise levels,
which an outlier inflates. Pose i's limit is the χ²(d_i) quantile at a per-session
false-rejection probability `FALSE_REJECTION`, over the χ²(d_i) median. The pose furthest beyond
its limit is rejected and the round repeats.

With hundreds of points per pose χ²(d) is narrow (d = 816: a limit of 1.2× the median), and a
noise model that is slightly wrong for every pose (intrinsics, target geometry: per-pose misfit
that no frame count averages away and that differs from pose to pose) would reject pose after
pose. So the poses' statistics are also compared with their own spread: the MAD of their
logarithms in units of χ²(d_i)'s (`dispersion`, ≈ 1 when the model holds). Beyond `OVERDISPERSED`
(twice chance: reached with under 1e-3 probability by 17 or more poses that fit the model) the
limit's logarithm is scaled by it, so a pose is rejected for being far out among the poses, not
for the model's shared imperfection.
"""

from __future__ import annotations

import numpy as np
from scipy.special import chdtri, gammaincinv, polygamma

from ..core.camera import Camera
from ..core.transforms import Transform
from .points import PointData
from .refine import Fit, refine
from .weighting import NoiseModel, estimate_noise

FALSE_REJECTION = 1e-3  # per session
MIN_KEPT = 6
OVERDISPERSED = 2.0
POINT_NAMES = {"plate": "dots"}  # what the reasons call a target's points (default "target points")


def chi2_median(dof) -> np.ndarray:
    """The χ² median of ``dof`` degrees of freedom, as scipy.stats' chi2.median computes it (scipy.stats
    itself takes a second to import, in every job that calibrates or plans)."""
    return 2 * gammaincinv(np.asarray(dof, float) / 2, 0.5)


def rejection_limit(n_poses: int, dof) -> np.ndarray:
    """Largest allowed ratio of a pose's whitened squared residuals (per χ² median of its ``dof``) to the
    median pose's: the χ² upper quantile (scipy.stats' chi2.isf) over its median."""
    return chdtri(np.asarray(dof, float), FALSE_REJECTION / n_poses) / chi2_median(dof)


def dispersion(statistic, dof) -> float:
    """Robust spread (1.4826 MAD) of the poses' log statistics, each in units of the standard
    deviation of log χ²(d_i) (√ψ'(d_i / 2)): about 1 when the noise model holds."""
    z = np.log(np.asarray(statistic) / chi2_median(dof)) / np.sqrt(polygamma(1, np.asarray(dof) / 2))
    return float(1.4826 * np.median(np.abs(z - np.median(z))))


def robust_fit(data: PointData, camera: Camera, start: Fit, rounds: int = 3) -> Fit:
    """Cauchy-loss fits with the scale re-taken from the median pose each round, so that a wrong
    reading, which inflates the first scale, loses its pull as the scale shrinks."""
    for _ in range(rounds):
        scale = max(float(np.median(start.pose_rms_px)), 1e-3)
        start = refine(data, camera, start.sensor, start.mount, start.estimate_mount, loss="cauchy", scale_px=3 * scale)
    return start


def reject_bad_poses(
    data: PointData,
    camera: Camera,
    sensor: Transform,
    mount: Transform,
    estimate_mount: bool,
    pixel_px: float = 0.0,
    depth: bool = False,
) -> tuple[np.ndarray, list[dict], Fit, NoiseModel]:
    """Indices of the kept poses, the rejected ``{pose, reason}``, and the ML fit and noise levels on the kept."""
    kept, rejected = np.arange(len(data)), []
    start = refine(data, camera, sensor, mount, estimate_mount)
    while True:
        used = data.subset(kept)
        start = robust_fit(used, camera, start)
        fit, noise = estimate_noise(used, camera, start, pixel_px, depth)
        dof = fit.mask.sum(axis=1)
        squares = np.sum(fit.weighted_residuals**2, axis=1)
        statistic = squares / chi2_median(dof)
        ratio = statistic / float(np.median(statistic))
        spread = dispersion(squares, dof)
        limit = rejection_limit(len(data), dof) ** (spread if spread > OVERDISPERSED else 1.0)
        worst = int(np.argmax(ratio / limit))
        if ratio[worst] <= limit[worst] or len(kept) <= MIN_KEPT:
            return kept, rejected, fit, noise
        rejected.append(
            {
                "pose": int(data.poses[kept[worst]]),
                "reason": f"reprojection rms {fit.pose_rms_px[worst]:.2f} px (median pose "
                f"{np.median(fit.pose_rms_px):.2f} px); weighted residual {ratio[worst]:.0f}x "
                f"the median pose's, limit {limit[worst]:.1f}x: wrong robot reading or misdetected "
                f"{POINT_NAMES.get(data.target_frame, 'target points')}",
            }
        )
        kept = np.delete(kept, worst)
