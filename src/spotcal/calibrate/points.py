"""Any target, both setups: M target points per pose, any of them missing in a view.

The two setups differ only in which robot transform sits between the target and the camera:

* ``eye_to_hand``: the camera is fixed, the target rides on the effector; unknowns
  ``camera_in_base`` (the sensor) and ``target_in_effector`` (the mount);
  ``p_camera = camera_in_base⁻¹ · effector_in_base_i · target_in_effector · p_target``;
* ``eye_in_hand``: the camera rides on the effector, the target is fixed; unknowns
  ``camera_in_effector`` and ``target_in_base``;
  ``p_camera = camera_in_effector⁻¹ · effector_in_base_i⁻¹ · target_in_base · p_target``.

So with ``chain_i`` = effector_in_base_i (eye-to-hand) or its inverse (eye-in-hand), the pose's
target points in the camera are ``sensor⁻¹ · chain_i · mount · p`` in both; every fit, closed
form and prediction here is written against that one chain (`PointData.chain`). The robot's
reading error is effector-frame in both (``reported = true @ error``, `spotcal.calibrate.weighting`).

``points.csv`` (the front end's detections) has one row per detected point of an accepted frame:
``frame, pose, point, u, v`` (distorted pixels) and optionally ``x, y, z`` (the point in the camera
frame, metres, from a 3-D camera) and ``area_px`` (the area of the thresholded region whose
centroid the point is, px²: the four-dot plate's dots, for the centroid-to-centre move,
`spotcal.calibrate.refine.centred_on_discs`); `point_data` averages a pose's frames per point.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np
import pandas as pd

from ..core.errors import SessionError
from ..core.transforms import Transform

SETUPS = ("eye_to_hand", "eye_in_hand")
SENSOR_PARENT = {"eye_to_hand": "base", "eye_in_hand": "effector"}
MOUNT_PARENT = {"eye_to_hand": "effector", "eye_in_hand": "base"}
PIXEL_COLUMNS = ["u", "v"]
CAMERA_COLUMNS = ["x", "y", "z"]
AREA_COLUMN = "area_px"
POINT_COLUMNS = ["frame", "pose", "point", *PIXEL_COLUMNS]
# calibration.json's leave-one-pose-out errors per pose (`spotcal.calibrate.validation`), here for the
# figures, which import no fitting
PER_POSE_COLUMNS = ["pose", "points", "px_median", "px_max", "mm_median", "mm_max"]


def chain_of(effector_in_base, setup: str) -> np.ndarray:
    """(N, 4, 4) the chain of readings ``effector_in_base`` (N, 4, 4) in ``setup`` (module docstring):
    the readings themselves eye-to-hand, their inverses eye-in-hand."""
    return effector_in_base if setup == "eye_to_hand" else np.linalg.inv(effector_in_base)


@dataclass(frozen=True)
class Estimate:
    """What a calibration method found: the sensor pose, the mount it used or found, and its poses."""

    name: str
    sensor: Transform  # camera_in_base or camera_in_effector
    mount: Transform  # target_in_effector or target_in_base (the plate's: plate_in_effector)
    poses_used: list[int]


@dataclass(frozen=True)
class PointData:
    """Per-pose observations of a target's M points (arrays indexed by pose, ascending pose id)."""

    poses: np.ndarray  # (N,) pose ids
    effector_in_base: np.ndarray  # (N, 4, 4) robot readings, metres
    pixels_px: np.ndarray  # (N, M, 2) mean distorted pixels, NaN where the point was not detected
    frames: np.ndarray  # (N,) frames averaged per pose
    target_points_m: np.ndarray  # (M, 3) the points in the target frame
    setup: str = "eye_to_hand"
    points_in_camera_m: np.ndarray | None = None  # (N, M, 3) measured by a 3-D camera, NaN where not
    target_frame: str = "target"  # the four-dot plate keeps its own name, "plate"
    pixel_px: float = float("nan")  # per-frame detection noise from the frames' scatter (NaN: no repeats)
    areas_px: np.ndarray | None = None  # (N, M) mean region area of each point (px², NaN where unseen): disc centroids
    joints_rad: np.ndarray | None = None  # (N, dof) the joint angles the readings are ``robot``'s kinematics of
    robot: object = None  # `core.robot.Robot` whose forward kinematics gave the readings (None: Cartesian readings)

    def __post_init__(self):
        if self.setup not in SETUPS:
            raise ValueError(f"setup must be one of {', '.join(SETUPS)}, not {self.setup!r}")

    def __len__(self) -> int:
        return len(self.poses)

    @property
    def points(self) -> int:
        return len(self.target_points_m)

    def subset(self, index) -> "PointData":
        index = np.asarray(index)
        per_pose = {"poses", "effector_in_base", "pixels_px", "frames", "points_in_camera_m", "areas_px", "joints_rad"}
        values = {f.name: getattr(self, f.name) for f in fields(self) if f.name in per_pose}
        return replace(self, **{k: None if v is None else v[index] for k, v in values.items()})

    @property
    def seen(self) -> np.ndarray:
        """(N, M) whether each point was detected in each pose."""
        return np.isfinite(self.pixels_px).all(axis=-1)

    @property
    def located(self) -> np.ndarray:
        """(N, M) whether a 3-D position was measured (all False without a 3-D camera)."""
        if self.points_in_camera_m is None:
            return np.zeros(self.pixels_px.shape[:2], bool)
        return self.seen & np.isfinite(self.points_in_camera_m).all(axis=-1)

    @property
    def chain(self) -> np.ndarray:
        """(N, 4, 4) the robot transform from the mount's parent frame to the sensor's (module docstring)."""
        return chain_of(self.effector_in_base, self.setup)

    @property
    def sensor_frames(self) -> tuple[str, str]:
        """(child, parent) of the sensor pose the calibration finds: camera_in_base or camera_in_effector."""
        return "camera", SENSOR_PARENT[self.setup]

    @property
    def mount_frames(self) -> tuple[str, str]:
        """(child, parent) of the target's mount: target_in_effector or target_in_base."""
        return self.target_frame, MOUNT_PARENT[self.setup]


def _numbers(table: pd.DataFrame, columns: list[str], path: Path, allow_missing: bool = False) -> np.ndarray:
    values = table[columns].apply(pd.to_numeric, errors="coerce").to_numpy(float)
    raw = table[columns]
    bad = ~np.isfinite(values) & ~(allow_missing & raw.isna().to_numpy())
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise SessionError(
            path, f"column '{columns[col]}' is {raw.iloc[row, col]!r}, not a finite number", int(table.index[row]) + 1
        )
    return values


def pooled_scatter_px(values, group) -> float:
    """Per-coordinate 1σ of values (K, c) about their group's mean, pooled; NaN without repeats."""
    values = np.asarray(values, float).reshape(len(group), -1)
    frame = pd.DataFrame(values).groupby(np.asarray(group))
    squares = float(((values - frame.transform("mean").to_numpy()) ** 2).sum())
    dof = int((frame.size() - 1).sum()) * values.shape[1]
    return float(np.sqrt(squares / dof)) if dof > 0 else float("nan")


def point_data(
    points_table: pd.DataFrame,
    effector_in_base_by_pose: dict,
    target_points_m,
    setup: str,
    path="points.csv",
    target_frame: str = "target",
    joints=None,
) -> PointData:
    """Per-pose observations from the points.csv table (index = 0-based file row, for messages).

    ``effector_in_base_by_pose``: pose id -> 4x4 robot reading; ``joints``: (robot, pose id -> joint
    angles, rad) where the readings are that robot's forward kinematics of them, else None. Poses
    without a detected point are not in the result (`unseen_poses` names them). ``x, y, z`` are
    averaged like the pixels where the table has them; an empty x, y, z field means that point had
    no 3-D measurement. So is ``area_px`` (the point's region area, px²), which must be a number in
    every row it is in.
    """
    path = Path(path)
    missing = [c for c in POINT_COLUMNS if c not in points_table.columns]
    if missing:
        raise SessionError(path, f"missing column(s) {', '.join(missing)}")
    target = np.asarray(target_points_m, float).reshape(-1, 3)
    ids = _numbers(points_table, ["frame", "pose", "point"], path).astype(int)
    pixels = _numbers(points_table, PIXEL_COLUMNS, path)
    _check_ids(points_table, ids, len(target), effector_in_base_by_pose, path)
    has_3d = all(c in points_table.columns for c in CAMERA_COLUMNS)
    xyz = _numbers(points_table, CAMERA_COLUMNS, path, allow_missing=True) if has_3d else None
    areas = _numbers(points_table, [AREA_COLUMN], path) if AREA_COLUMN in points_table.columns else None
    poses = np.unique(ids[:, 1])
    pose_index, point = np.searchsorted(poses, ids[:, 1]), ids[:, 2]
    frames = pd.Series(ids[:, 0]).groupby(ids[:, 1]).nunique().reindex(poses).to_numpy(int)
    key = pose_index * len(target) + point
    return PointData(
        poses=poses,
        effector_in_base=np.stack([np.asarray(effector_in_base_by_pose[p], float) for p in poses]),
        pixels_px=_per_point_mean(pixels, key, len(poses), len(target)),
        frames=frames,
        target_points_m=target,
        setup=setup,
        points_in_camera_m=None if xyz is None else _per_point_mean(xyz, key, len(poses), len(target)),
        target_frame=target_frame,
        pixel_px=pooled_scatter_px(pixels, key),
        areas_px=None if areas is None else _per_point_mean(areas, key, len(poses), len(target))[..., 0],
        joints_rad=None if joints is None else np.stack([np.asarray(joints[1][p], float) for p in poses]),
        robot=None if joints is None else joints[0],
    )


def _check_ids(table, ids, points: int, effector_in_base_by_pose, path) -> None:
    checks = (
        (~np.isin(ids[:, 2], np.arange(points)), f"point id must be one of 0..{points - 1}"),
        (~np.isin(ids[:, 1], list(effector_in_base_by_pose)), "pose is not in poses.csv"),
        (pd.DataFrame(ids[:, [0, 2]]).duplicated().to_numpy(), "the same point of the same frame listed twice"),
        (pd.Series(ids[:, 1]).groupby(ids[:, 0]).transform("nunique").to_numpy() > 1, "a frame with two poses"),
    )
    for bad, message in checks:
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise SessionError(path, f"{message} (frame {ids[row, 0]}, pose {ids[row, 1]})", int(table.index[row]) + 1)


def _per_point_mean(values, key, poses: int, points: int) -> np.ndarray:
    """(poses, points, c) mean of the rows' values per key (pose index · points + point), NaN where none."""
    means = pd.DataFrame(values).groupby(key).mean()
    out = np.full((poses * points, values.shape[1]), np.nan)
    out[means.index.to_numpy()] = means.to_numpy()
    return out.reshape(poses, points, -1)


def unseen_poses(effector_in_base_by_pose: dict, data: PointData) -> list[dict]:
    """``{pose, reason}`` of every robot pose without a detected target point (never dropped silently)."""
    return [
        {"pose": int(p), "reason": "no target point detected in any frame"}
        for p in sorted(set(effector_in_base_by_pose) - set(data.poses.tolist()))
    ]
