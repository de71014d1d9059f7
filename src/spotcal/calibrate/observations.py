"""Per-pose observations from the detect (frames.csv) and localise (pose_positions.csv) stages.

The robot pose is per pose (every frame of a pose shares it); pixels are the per-pose mean of the
frames whose status is ``ok``, in distorted image coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..core.errors import SessionError
from ..core.robot import Robot, load_robot, urdf_path
from ..core.tables import read_csv_checked
from ..core.transforms import Transform
from ..session.model import POSE_COLUMNS, Session, joint_columns
from .points import PointData, pooled_scatter_px

DOT_PX = [f"{a}{k}" for k in range(1, 5) for a in ("u", "v")]
CENTRE_PX = ["uc", "vc"]
DOT_M = [f"{a}{k}" for k in range(1, 5) for a in ("x", "y", "z")]
CENTRE_M = ["X", "Y", "Z"]
SIZES = [f"size{k}" for k in range(1, 5)]
CALIBRATE_FIRST = "run the calibrate stage first"  # the hint when calibration.json is missing


@dataclass(frozen=True)
class PoseData:
    """Arrays indexed by pose (ascending pose id)."""

    poses: np.ndarray  # (N,) pose ids
    effector_in_base: np.ndarray  # (N, 4, 4) robot reading, metres
    dots_px: np.ndarray  # (N, 4, 2) mean distorted pixels of dots 1..4
    centre_px: np.ndarray  # (N, 2) mean distorted pixel of the plate centre
    frames: np.ndarray  # (N,) number of ok frames averaged
    centre_in_camera_m: np.ndarray  # (N, 3) localise stage's centre (NaN where missing)
    dots_in_camera_m: np.ndarray  # (N, 4, 3) localise stage's dots (NaN where missing)
    sizes_px: np.ndarray | None = None  # (N, 4) mean region size of each dot, px² (None: not detected)

    def __len__(self) -> int:
        return len(self.poses)

    def subset(self, index) -> "PoseData":
        index = np.asarray(index)
        values = (getattr(self, f) for f in self.__dataclass_fields__)
        return PoseData(*(None if v is None else v[index] for v in values))

    def effector(self, i: int) -> Transform:
        return Transform.from_matrix(self.effector_in_base[i], "effector", "base")

    def points(self, dots_in_plate_m) -> PointData:
        """The four dots as the general engine's target points (eye-to-hand, frame "plate")."""
        return PointData(
            self.poses,
            self.effector_in_base,
            self.dots_px,
            self.frames,
            np.asarray(dots_in_plate_m, float),
            target_frame="plate",
        )


def _numeric(table: pd.DataFrame, columns: list[str], path: Path) -> np.ndarray:
    values = table[columns].apply(pd.to_numeric, errors="coerce").to_numpy(float)
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raw_value = table[columns[col]].iloc[row]
        raise SessionError(
            path, f"column '{columns[col]}' is {raw_value!r}, not a finite number", int(table.index[row]) + 1
        )
    return values


def read_frames(path, sizes: bool = False) -> pd.DataFrame:
    """The ``ok`` rows of frames.csv: frame, pose, dot and centre pixels, and with ``sizes`` the
    dots' region sizes (NaN where not a number; `pose_data` refuses those) (index = 0-based file row)."""
    path = Path(path)
    table = read_csv_checked(
        path, ["frame", "pose", "status", *DOT_PX, *CENTRE_PX, *(SIZES if sizes else [])], skipinitialspace=True
    )
    ok = table[table["status"].astype(str).str.strip() == "ok"]
    values = _numeric(ok, ["frame", "pose", *DOT_PX, *CENTRE_PX], path)
    out = pd.DataFrame(values, columns=["frame", "pose", *DOT_PX, *CENTRE_PX], index=ok.index)
    if sizes:
        out[SIZES] = ok[SIZES].apply(pd.to_numeric, errors="coerce")
    return out.astype({"frame": int, "pose": int})


def read_pose_positions(path) -> pd.DataFrame:
    """pose_positions.csv indexed by pose id: dot and centre positions in the camera frame (metres)."""
    path = Path(path)
    table = read_csv_checked(path, ["pose", *DOT_M, *CENTRE_M], skipinitialspace=True)
    values = _numeric(table, ["pose", *DOT_M, *CENTRE_M], path)
    out = pd.DataFrame(values[:, 1:], columns=[*DOT_M, *CENTRE_M], index=values[:, 0].astype(int))
    if out.index.duplicated().any():
        row = int(np.flatnonzero(out.index.duplicated())[0]) + 1
        raise SessionError(path, f"pose {out.index[row - 1]} listed twice", row)
    return out


def first_effector_per_pose(session: Session) -> dict[int, np.ndarray]:
    """effector_in_base (4x4) of each pose, from its first row in poses.csv."""
    first = session.frames.reset_index(drop=True).groupby("pose", sort=True).head(1)
    return {int(p): session.effector_in_base[i].matrix for i, p in zip(first.index, first["pose"])}


def first_joints_per_pose(session: Session) -> tuple[Robot, dict[int, np.ndarray]] | None:
    """The robot and each pose's joint angles (rad, its first row in poses.csv) where the readings
    are that robot's forward kinematics of them (poses.csv gives q1..qN and no x..qw); else None."""
    table = session.frames.reset_index(drop=True)
    joints = joint_columns(table.columns)
    if session.robot is None or not joints or any(c in table.columns for c in POSE_COLUMNS):
        return None
    robot = load_robot(str(urdf_path(session.robot.urdf, session.folder)), session.robot.frame)
    first = table.groupby("pose", sort=True).head(1)
    return robot, {int(p): q for p, q in zip(first["pose"], first[joints].to_numpy(float))}


def pose_data(
    session: Session, frames_csv, pose_positions_csv=None, frames: pd.DataFrame | None = None
) -> tuple[PoseData, list[dict], float]:
    """Per-pose observations from frames.csv (``frames``: its `read_frames` table where the caller has
    read it already), the poses dropped for want of a detected frame (never silently) and the
    detection noise measured as the frames' scatter about their pose mean (px, per coordinate)."""
    if session.effector_in_base is None:
        raise SessionError(session.folder / "session.yaml", "calibration needs a 'calibration' session with arm poses")
    effector = first_effector_per_pose(session)
    frames = read_frames(frames_csv, sizes=True) if frames is None else frames
    unknown = sorted(set(frames["pose"]) - set(effector))
    if unknown:
        row = int(frames.index[frames["pose"] == unknown[0]][0]) + 1
        raise SessionError(frames_csv, f"pose {unknown[0]} is not in {session.folder / 'poses.csv'}", row)
    means = frames.drop(columns="frame").groupby("pose", sort=True).mean()
    counts = frames.groupby("pose", sort=True).size()
    dropped = [
        {"pose": int(p), "reason": "no frame with all four dots detected"}
        for p in sorted(set(effector) - set(means.index))
    ]
    poses = means.index.to_numpy(int)
    positions = (
        read_pose_positions(pose_positions_csv)
        if pose_positions_csv is not None
        else pd.DataFrame(columns=[*DOT_M, *CENTRE_M])
    )
    located = positions.reindex(poses)
    sizes = means[SIZES].to_numpy(float)
    if not np.isfinite(sizes).all():
        raise SessionError(Path(frames_csv), "columns size1..size4 must be numbers in every ok row")
    data = PoseData(
        poses=poses,
        effector_in_base=np.stack([effector[p] for p in poses]) if len(poses) else np.zeros((0, 4, 4)),
        dots_px=means[DOT_PX].to_numpy(float).reshape(-1, 4, 2),
        centre_px=means[CENTRE_PX].to_numpy(float),
        frames=counts.to_numpy(int),
        centre_in_camera_m=located[CENTRE_M].to_numpy(float),
        dots_in_camera_m=located[DOT_M].to_numpy(float).reshape(-1, 4, 3),
        sizes_px=sizes,
    )
    return data, dropped, pooled_scatter_px(frames[DOT_PX].to_numpy(float), frames["pose"].to_numpy())
