"""The calibrate stage's figures: every method's leave-one-pose-out error and the recommended
estimate's validation per pose (calibrate_figures.json)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..core.figures import Manifest
from ..core.tables import write_csv
from . import plots
from .points import PER_POSE_COLUMNS


def add_validation(manifest: Manifest, validation: dict) -> None:
    """The per-pose leave-one-pose-out table under tables/ and its plot (calibration.json's ``validation``)."""
    per_pose = pd.DataFrame(validation["per_pose"])[PER_POSE_COLUMNS]
    write_csv(manifest.folder / "tables" / "validation_per_pose.csv", per_pose)
    manifest.add(
        plots.plot_held_out(per_pose, validation),
        "plots/validation_per_pose.png",
        "Leave-one-pose-out validation",
        f"Each of {validation['poses']} poses left out in turn: {validation['refit']}, refitted on the other "
        f"poses, predicts its target points from its robot reading alone ({validation['points']} points in all). "
        f"Pixels: distance from the detected point; millimetres: "
        f"{validation['mm']}. Median {validation['loo_px_median']:.2f} px / {validation['loo_mm_median']:.2f} mm, "
        f"95th percentile {validation['loo_px_p95']:.2f} px / {validation['loo_mm_p95']:.2f} mm. This is the "
        "accuracy without ground truth: it includes the held-out reading's own error.",
    )


def write_point_figures(calibration: dict, manifest_path) -> Path:
    """A session of any target: every method's leave-one-pose-out error and the recommended
    estimate's per-pose validation, and calibrate_figures.json."""
    manifest = Manifest(Path(manifest_path).parent)
    manifest.add(
        plots.plot_methods(calibration["methods"], calibration["method"]),
        "plots/methods_held_out.png",
        "Every method, judged by the poses it did not see",
        "Leave-one-pose-out error of each estimator (OpenCV's closed forms from per-view PnP, the plain "
        "reprojection least squares, the maximum-likelihood fit with the noise model): median and 95th "
        f"percentile over every held-out point. Recommended: {calibration['method']} "
        f"({calibration['method_choice']['rule']}; paired t = {calibration['method_choice']['paired_t']:.2f}).",
    )
    add_validation(manifest, calibration["validation"])
    return manifest.write(manifest_path)
