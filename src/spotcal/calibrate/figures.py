"""The calibrate stage's figures and tables: Fig. 22–25 and Table 1, the leave-one-pose-out
validation per pose, Table 2 of the dot search."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..core.figures import Manifest
from ..core.tables import write_csv
from ..core.transforms import Transform
from ..thesis.metrics import error_vs_position
from . import plots
from .points import PER_POSE_COLUMNS

THESIS_METHOD = "method3_centres_pnp"


def write_figures(
    calibration: dict, incremental: pd.DataFrame, poses, centre_in_camera_m, centres_in_base_m, manifest_path
) -> Path:
    """Fig. 22–25 under plots/, Table 1 and the Fig. 25 values under tables/, and calibrate_figures.json."""
    manifest = Manifest(Path(manifest_path).parent)
    out = manifest.folder
    best = Transform.from_matrix(calibration["camera_in_base"], "camera", "base")
    thesis = Transform.from_matrix(calibration["methods"][THESIS_METHOD]["camera_in_base"], "camera", "base")
    by_position = error_vs_position(thesis, poses, centre_in_camera_m, centres_in_base_m)
    write_csv(out / "tables" / "table1_errors.csv", incremental[["step", "poses", "err_curr_m", "err_tot_m"]])
    write_csv(out / "tables" / "fig25_error_vs_position.csv", by_position)
    manifest.add(
        plots.plot_positions(centres_in_base_m, best),
        "plots/fig22_positions.png",
        "Fig. 22: measurement positions",
        "Plate centres in the base frame (robot readings), the robot base at the origin and the "
        "recommended camera position with its optical axis.",
    )
    manifest.add(
        plots.plot_drift(incremental),
        "plots/fig23_drift.png",
        "Fig. 23: change of the calibration during the process",
        "|i − i0| of method 3's translation and Euler angles (ZYZ, and roll-pitch-yaw) against "
        "the number of poses, i0 the value after the 4th pose.",
    )
    manifest.add(
        plots.plot_errors(incremental),
        "plots/fig24_errors.png",
        "Fig. 24 / Table 1: errors per step",
        "err_curr: mean Δp (eq. 35) over the pairs used at step j; err_tot: over all pairs, "
        "with method 3's matrix of step j.",
    )
    manifest.add(
        plots.plot_error_vs_position(by_position),
        "plots/fig25_error_vs_position.png",
        "Fig. 25: error against position",
        "Δp of every pose with method 3's final matrix against the localised C_z, C_x, C_y.",
    )
    add_validation(manifest, calibration["validation"])
    return manifest.write(manifest_path)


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


def write_dot_search(table: pd.DataFrame, calibration_session: str, manifest_path) -> Path:
    """Table 2 under tables/, δp per point under plots/, and dot_search_figures.json."""
    manifest = Manifest(Path(manifest_path).parent)
    write_csv(manifest.folder / "tables" / "table2_dot_search.csv", table)
    manifest.add(
        plots.plot_dot_search(table, calibration_session),
        "plots/table2_dot_search.png",
        "Table 2: dot search",
        f"Points localised in the camera frame, mapped to base with camera_in_base of "
        f"'{calibration_session}', against the same points measured in base (δp = measured − computed).",
    )
    return manifest.write(manifest_path)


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
