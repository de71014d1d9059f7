"""One calibration of one session: every method, the recommended estimate and its uncertainty."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..session.model import Session
from . import methods
from .checks import require_poses
from .closed_forms import closed_forms
from .observations import PoseData
from .points import Estimate
from .refine import Fit, centred_on_dots
from .robust import reject_bad_poses
from .uncertainty import bootstrap, covariance, sigma_components
from .validation import leave_one_out, noise_fixed_refit, reprojection_rms_px
from .weighting import NoiseModel

RECOMMENDED = "refined_all_dots"


@dataclass(frozen=True)
class Calibration:
    session: str
    data: PoseData  # the poses used (after rejection), in pose order
    estimates: dict[str, Estimate]  # by method name, the recommended one included
    rms_px: dict[str, float]  # reprojection rms of all dots of the used poses
    steps: list[Estimate]  # method 3 after each stored pose from the 4th on
    fit: Fit  # the recommended estimate's refinement
    covariance: np.ndarray
    bootstrap: dict
    rejected: list[dict]  # {pose, reason}
    estimate_plate: bool
    noise: NoiseModel  # the levels the recommended fit weighted the poses with
    dot_radius_m: float  # recovered from the region sizes, for the centroid-to-centre move
    validation: pd.DataFrame  # the recommended's leave-one-pose-out errors (`validation.leave_one_out`)

    @property
    def recommended(self) -> Estimate:
        return self.estimates[RECOMMENDED]


def centred_start(session: Session, data: PoseData) -> tuple[Estimate, PoseData, float]:
    """Method 3 on all detected poses, and from it the detected dots moved to the images of their
    centres (`refine.centred_on_dots`) with the dot radius (m): what every fit starts from."""
    start = methods.method3_centres_pnp(data, session.camera, session.plate.in_effector)
    centred, radius_m = centred_on_dots(
        data,
        session.camera,
        session.plate.dots_in_plate_m,
        start.sensor,
        session.plate.in_effector,
        data.sizes_px,
    )
    return start, centred, radius_m


def _comparison_methods(data: PoseData, session: Session, estimate_plate: bool) -> list[Estimate]:
    """The thesis's three methods and OpenCV's closed forms (`closed_forms`) on the four dots."""
    plate, camera = session.plate, session.camera
    found = [
        methods.method1_pose_based(data, camera, plate.dots_in_plate_m, plate.in_effector, estimate_plate),
        methods.method3_centres_pnp(data, camera, plate.in_effector),
    ]
    if np.isfinite(data.centre_in_camera_m).all(axis=1).sum() >= 3:
        found.append(methods.method2_point_pairs(data, plate.in_effector))
    stated = None if estimate_plate else plate.in_effector
    return found + list(closed_forms(data.points(plate.dots_in_plate_m), camera, stated).values())


def calibrate(
    session: Session, data: PoseData, dropped: list[dict], pixel_px: float, frames_csv, bootstrap_samples: int = 200
) -> Calibration:
    """Reject bad poses, run every method on the rest, refine all dots by ML, and estimate the 1σ.

    ``pixel_px``: the detection noise per frame (NaN when no pose has two frames: then the
    per-pose floor of the noise model carries it).
    """
    require_poses(len(data), frames_csv)
    plate, camera = session.plate, session.camera
    estimate_plate = not plate.in_effector_known
    start, data, radius_m = centred_start(session, data)
    points = data.points(plate.dots_in_plate_m)
    kept, rejected, fit, noise = reject_bad_poses(
        points,
        camera,
        start.sensor,
        plate.in_effector,
        estimate_plate,
        0.0 if np.isnan(pixel_px) else pixel_px,
    )
    used = data.subset(kept)
    refined = Estimate(RECOMMENDED, fit.sensor, fit.mount, used.poses.tolist())
    estimates = {e.name: e for e in [*_comparison_methods(used, session, estimate_plate), refined]}
    return Calibration(
        session=session.name,
        data=used,
        estimates=dict(sorted(estimates.items())),
        rms_px={name: reprojection_rms_px(e, points.subset(kept), camera) for name, e in sorted(estimates.items())},
        steps=methods.incremental(used, camera, plate.in_effector),
        fit=fit,
        covariance=covariance(fit),
        bootstrap=bootstrap(points.subset(kept), camera, fit, bootstrap_samples),
        rejected=sorted(dropped + rejected, key=lambda r: r["pose"]),
        estimate_plate=estimate_plate,
        noise=noise,
        dot_radius_m=radius_m,
        validation=leave_one_out(points.subset(kept), camera, noise_fixed_refit(camera, fit, noise)),
    )


def uncertainty_summary(calibration: Calibration) -> dict:
    """The 1σ reported next to the result, with its bootstrap check."""
    sigma = sigma_components(calibration.covariance)
    return {
        **sigma,
        "model": "cluster-robust Jacobian sandwich (per pose, CR3); rotation about base axes",
        "bootstrap": calibration.bootstrap,
        "noise_model": calibration.noise.to_dict(),
    }
