"""The calibrate stage's figures: the rig in 3-D, every method's leave-one-pose-out error and the
recommended estimate's validation per pose (calibrate_figures.json)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..core.figures import Manifest, save_figure
from ..core.parallel import fork_map
from ..core.tables import write_csv
from ..session.targets import SENSOR_NAME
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


ARM_FIGURE = "plots/arm_correction.png"
ARM_COLUMNS = ["pose", "dx_mm", "dy_mm", "dz_mm", "shift_mm", "turn_deg", "loo_px_with", "loo_px_without"]


def add_arm(manifest: Manifest, arm: dict) -> None:
    """The arm's error over the poses (calibration.json ``arm_model``): its table under tables/ and its plot."""
    per_pose = pd.DataFrame(arm["per_pose"])[ARM_COLUMNS]
    write_csv(manifest.folder / "tables" / "arm_correction_per_pose.csv", per_pose)
    tried = ", ".join(f"{name} (paired t {m['paired_t']:.2f})" for name, m in arm["models"].items() if "paired_t" in m)
    manifest.add(
        plots.plot_arm_correction(per_pose, arm["name"]),
        ARM_FIGURE,
        "The arm's own error over the poses",
        f"{arm['meaning']} Top: the correction of the chosen model ({arm['name']}: {arm['what']}) at each pose, the "
        "shift of the effector's reading in mm along the robot's base axes"
        + (" and its turn in degrees" if arm["name"] == "affine_rotation" else "")
        + "; bottom: each pose's held-out RMS pixel error, predicted from the other poses with the readings as "
        f"reported and corrected by the model (refitted without the pose). Models tried: {tried or 'none'}; "
        f"{arm['rule']}.",
    )


# The rig's picture (the report's answer box shows it) and its thumbnail for the index, which the
# manifest entry names under "thumbnail".
RIG_FIGURE, RIG_THUMBNAIL = "plots/rig.png", "plots/rig_thumbnail.png"
MOUNTS = ("target_in_effector", "target_in_base", "plate_in_effector")


def add_rig(manifest: Manifest, calibration: dict, effector_in_base: dict, target_points_m, camera) -> None:
    """The rig in 3-D and from the camera (`plots.plot_rig`) of calibration.json's recommended
    answer, with its thumbnail."""
    setup = calibration.get("setup", "eye_to_hand")
    mount = next(key for key in MOUNTS if key in calibration)
    used = (calibration["methods"].get(calibration["method"]) or {}).get("poses_used") or sorted(effector_in_base)
    rejected = [r["pose"] for r in calibration.get("poses_rejected") or []]
    args = (setup, calibration[SENSOR_NAME[setup]], calibration[mount], effector_in_base, used, rejected)
    save_figure(plots.plot_rig(*args, target_points_m, camera, thumbnail=True), manifest.folder / RIG_THUMBNAIL)
    where = (
        "the camera fixed, the target on the effector at each pose"
        if setup == "eye_to_hand"
        else "the camera on the effector (its centre at each pose), the target fixed"
    )
    manifest.add(
        plots.plot_rig(*args, target_points_m, camera),
        RIG_FIGURE,
        "The rig: where the answer puts the camera",
        f"Left: the robot's base frame, {where}; blue the poses the answer used ({len(used)}), red those "
        f"it rejected ({len(rejected)}). The camera is drawn at the recommended {SENSOR_NAME[setup]} with its field "
        "of view reaching as far as the target and its axes in the optical convention (x right, y down, z "
        "ahead); all to scale. Right: where the camera sees the target at each pose (pinhole, distortion left "
        "out), numbered by pose.",
    )
    manifest.entries[-1]["thumbnail"] = RIG_THUMBNAIL


def write_point_figures(
    calibration: dict, manifest_path, effector_in_base: dict | None = None, target_points_m=None, camera=None
) -> Path:
    """A session of any target: the rig (where ``effector_in_base``, pose id -> 4x4, the target's
    points in its frame and the ``camera`` intrinsics are given), every method's leave-one-pose-out
    error and the recommended estimate's per-pose validation, and calibrate_figures.json; the
    figures drawn on the job's cores (`parallel.fork_map`), listed in this order."""
    folder = Path(manifest_path).parent
    parts = []
    if effector_in_base and target_points_m is not None and camera is not None:
        parts.append(lambda manifest: add_rig(manifest, calibration, effector_in_base, target_points_m, camera))
    parts += [
        lambda manifest: add_methods(manifest, calibration),
        lambda manifest: add_validation(manifest, calibration["validation"]),
    ]
    arm = calibration.get("arm_model") or {}
    if arm.get("per_pose") and arm["name"] != "plain":  # a plain model moves no reading: nothing to draw
        parts.append(lambda manifest: add_arm(manifest, arm))

    def entries(add) -> list[dict]:
        drawn = Manifest(folder)
        add(drawn)
        return drawn.entries

    manifest = Manifest(folder, [entry for part in fork_map(entries, parts) for entry in part])
    return manifest.write(manifest_path)


def add_methods(manifest: Manifest, calibration: dict) -> None:
    """Every method's leave-one-pose-out error (calibration.json's ``methods``), the recommended one marked."""
    choice = calibration["method_choice"]
    test = f"; paired t = {choice['paired_t']:.2f}" if "paired_t" in choice else ""
    manifest.add(
        plots.plot_methods(calibration["methods"], calibration["method"]),
        "plots/methods_held_out.png",
        "Every method, judged by the poses it did not see",
        "Leave-one-pose-out error of each estimator (OpenCV's closed forms from per-view PnP, the plain "
        "reprojection least squares, the maximum-likelihood fit with the noise model): median and 95th "
        f"percentile over every held-out point. Recommended: {calibration['method']} "
        f"({choice['rule']}{test}).",
    )
