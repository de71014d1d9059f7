"""Accuracy without truth: leave-one-pose-out validation.

On real data there is no true camera pose, so the honest accuracy figure is how well a
calibration predicts a pose it was not fitted on. For each kept pose i the estimator is refitted
without it, pose i's target points are predicted in the image from its robot reading alone
(sensor⁻¹ · chain_i · mount · p), and the prediction is compared with what was detected:

* pixels: the distance between predicted and detected point, per point;
* millimetres: where a 3-D camera measured the point, its 3-D distance from the predicted one;
  else the pixel error scaled to the point's predicted depth, √((Δu·z/fx)² + (Δv·z/fy)²): the
  lateral error at the point's distance (distortion's local change of scale neglected).

The error includes the held-out reading's own error, which no calibration can predict: it is what
a user of the calibration meets when the arm goes somewhere and the camera is asked where.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import pandas as pd

from ..core.camera import Camera, project_px
from ..core.parallel import fork_map
from ..core.transforms import Transform
from .points import PER_POSE_COLUMNS, Estimate, PointData
from .refine import Fit, Linearised, camera_points, points_in_parent, project
from .weighting import NoiseModel, noise_whitening

# poses -> (sensor, mount) or (sensor, mount, `arm.ArmCorrection` the held-out readings are corrected by)
Estimator = Callable[[PointData], tuple]
COLUMNS = ["pose", "point", "error_px", "error_mm", "measured_3d", "du_px", "dv_px"]
LATERAL = "the pixel error times the predicted depth over the focal length (the lateral error at the point's distance)"


def reprojection_rms_px(estimate: Estimate, data: PointData, camera: Camera) -> float:
    """RMS over the detected point coordinates of the poses the estimate used."""
    used = data.subset(np.flatnonzero(np.isin(data.poses, estimate.poses_used)))
    points = points_in_parent(used.chain, estimate.mount.matrix, used.target_points_m)
    delta = project(estimate.sensor.matrix, points, camera) - used.pixels_px
    return float(np.sqrt(np.mean(delta[used.seen] ** 2)))


def prediction_errors(data: PointData, camera: Camera, sensor: Transform, mount: Transform) -> pd.DataFrame:
    """One row per detected point of ``data``: its pixel and metric error under (sensor, mount)."""
    return pd.DataFrame(_errors(data, camera, sensor, mount), columns=COLUMNS)


def _errors(data: PointData, camera: Camera, sensor: Transform, mount: Transform) -> dict[str, np.ndarray]:
    """`prediction_errors`'s columns: what a fold returns (from a worker, arrays pickle for less than a table)."""
    in_camera = camera_points(sensor.matrix, points_in_parent(data.chain, mount.matrix, data.target_points_m))
    delta = project_px(camera, in_camera) - data.pixels_px
    seen, located = data.seen, data.located
    lateral_m = np.hypot(delta[..., 0] * in_camera[..., 2] / camera.fx, delta[..., 1] * in_camera[..., 2] / camera.fy)
    error_m = lateral_m
    if data.points_in_camera_m is not None:
        distance_m = np.linalg.norm(np.nan_to_num(data.points_in_camera_m) - in_camera, axis=-1)
        error_m = np.where(located, distance_m, lateral_m)
    pose, point = np.nonzero(seen)
    return {
        "pose": data.poses[pose],
        "point": point,
        "error_px": np.linalg.norm(delta, axis=-1)[seen],
        "error_mm": error_m[seen] * 1e3,
        "measured_3d": located[seen],
        "du_px": delta[..., 0][seen],
        "dv_px": delta[..., 1][seen],
    }


def leave_one_out(data: PointData, camera: Camera, estimator: Estimator) -> pd.DataFrame:
    """`prediction_errors` of every pose from the estimate fitted on all the other poses (its
    reading corrected by the estimate's arm model where it has one)."""
    return _table(fork_map(lambda i: _held_out(data, camera, estimator, i), range(len(data))))  # independent folds


def leave_one_out_each(data: PointData, camera: Camera, estimators: dict[str, Estimator]) -> dict[str, pd.DataFrame]:
    """`leave_one_out` of every estimator by name, all their folds at once on the job's cores; an
    estimator that fails (ValueError) without some pose has none."""
    names = sorted(estimators)

    def fold(piece):
        try:
            return _held_out(data, camera, estimators[piece[0]], piece[1])
        except ValueError:
            return None

    folds = fork_map(fold, [(name, i) for name in names for i in range(len(data))])
    tables = {name: folds[k * len(data) : (k + 1) * len(data)] for k, name in enumerate(names)}
    return {name: _table(found) for name, found in tables.items() if all(fold is not None for fold in found)}


def _table(folds: list[dict]) -> pd.DataFrame:
    """The folds' `_errors` as one table."""
    if not folds:
        return pd.DataFrame(columns=COLUMNS)
    return pd.DataFrame({column: np.concatenate([fold[column] for fold in folds]) for column in COLUMNS})


def _held_out(data: PointData, camera: Camera, estimator: Estimator, i: int) -> dict[str, np.ndarray]:
    """`_errors` of pose ``i`` from the estimate fitted on the other poses."""
    sensor, mount, *arm = estimator(data.subset(np.delete(np.arange(len(data)), i)))
    held = data.subset([i])
    if arm and arm[0] is not None:
        held = arm[0].apply(held)
    return _errors(held, camera, sensor, mount)


NOISE_FIXED = (
    "the maximum-likelihood fit with the full fit's noise levels kept, redone without the pose as one Gauss-Newton "
    "step from the full fit"
)
UNWEIGHTED = "the unweighted least-squares fit, redone without the pose as one Gauss-Newton step from the full fit"


def noise_fixed_refit(data: PointData, camera: Camera, fit: Fit, noise: NoiseModel) -> Estimator:
    """The recommended ML fit (on ``data``) redone on some of its poses with the full fit's noise
    levels kept (not re-estimated: the levels move little with one pose less, and this skips the
    profile likelihood): each pose whitened at the full fit's solution, one Gauss–Newton step from
    there (`refine.Linearised`)."""
    weights = noise_whitening(data, camera, fit.sensor, fit.mount, noise, fit.depth, fit.arm)
    return Linearised.at(fit, data, camera, weights).refit


def per_pose(table: pd.DataFrame) -> pd.DataFrame:
    """One row per held-out pose: its points and their median and largest pixel and metric errors."""
    by_pose = table.groupby("pose", sort=True)
    out = pd.DataFrame(
        {
            "points": by_pose.size(),
            "px_median": by_pose["error_px"].median(),
            "px_max": by_pose["error_px"].max(),
            "mm_median": by_pose["error_mm"].median(),
            "mm_max": by_pose["error_mm"].max(),
        }
    )
    return out.reset_index()[PER_POSE_COLUMNS]


def headline(table: pd.DataFrame) -> dict:
    """Medians and 95th percentiles over all held-out points, and how many poses were held out."""
    return {
        "loo_px_median": float(np.median(table["error_px"])),
        "loo_px_p95": float(np.percentile(table["error_px"], 95)),
        "loo_mm_median": float(np.median(table["error_mm"])),
        "loo_mm_p95": float(np.percentile(table["error_mm"], 95)),
        "poses": int(table["pose"].nunique()),
    }


def summary(table: pd.DataFrame, refit: str) -> dict:
    """calibration.json's ``validation``: the `headline`, how each pose's estimate was refitted
    (``refit``), what the millimetres are, and per pose."""
    measured = table["measured_3d"]
    what = "the 3-D distance from the point the 3-D camera measured" if measured.all() else LATERAL
    if measured.any() and not measured.all():
        what = f"the 3-D distance where the 3-D camera measured the point, else {LATERAL}"
    return {
        **headline(table),
        "points": len(table),
        "mm": what,
        "refit": refit,
        "per_pose": per_pose(table).to_dict(orient="records"),
    }
