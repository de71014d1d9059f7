"""The arm's error as joint-angle offsets: where the readings are a URDF's forward kinematics of
the joint angles the controller reported (poses.csv gives q1..qN), the true angles are the reported
ones minus an offset per joint (the encoders' zeros; thesis §5.3, "uncalibrated kinematics").

Only offsets the data can tell apart from the unknowns fitted with them are fitted
(`identifiable`): the first joint turns the whole arm about an axis fixed in the base, so its
offset is a fixed turn of everything the base holds (eye-to-hand: the camera, ``camera_in_base``;
eye-in-hand: the target, ``target_in_base``); the last joint turns what the flange holds about an
axis fixed in the flange (eye-to-hand: the target's mount, ``target_in_effector``; eye-in-hand: the
camera, ``camera_in_effector``). Each is therefore the same as a change of that unknown, and is
fitted only where that unknown is held as stated (the mount, ``mount_known``; the sensor pose is
always estimated). A sliding joint's offset (a length: irp6ot's track) and link-length errors are
not modelled.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .points import PointData

NAME = "joint_offsets"
WHAT = "joint angles q' = q - d, the readings the URDF's forward kinematics of q' (d: one offset per fitted joint)"
FIRST = "turn about (or shift along) the base's first-joint axis"
LAST = "turn about the flange's last-joint axis"
HELD = {  # what takes up a first and a last joint's offset: it moves the same at every pose
    "eye_to_hand": (f"the camera's {FIRST} (camera_in_base absorbs it)", f"the mount's {LAST} (target_in_effector)"),
    "eye_in_hand": (f"the target's {FIRST} (target_in_base absorbs it)", f"the camera's {LAST} (camera_in_effector)"),
}
SLIDING = "a sliding joint (its offset a length: not modelled)"


def identifiable(revolute, setup: str, estimate_mount: bool) -> tuple[tuple[int, ...], dict[int, str]]:
    """The 0-based joints whose offsets are fitted, and why each other one is not (module docstring);
    ``revolute``: (dof,) whether each joint turns (`core.robot.Robot.revolute`)."""
    dof = len(revolute)
    held = {j: SLIDING for j in range(dof) if not revolute[j]}
    if setup == "eye_to_hand" or estimate_mount:
        held[0] = HELD[setup][0]
    if setup == "eye_in_hand" or estimate_mount:
        held[dof - 1] = HELD[setup][1]
    return tuple(j for j in range(dof) if j not in held), held


def joint_name(index: int) -> str:
    return f"q{index + 1}"


@dataclass(frozen=True)
class JointOffsets:
    """Offsets (rad, reported minus true) of the ``joints`` of ``PointData.robot``: an `arm` model."""

    joints: tuple[int, ...]  # 0-based, in joint order
    values: np.ndarray  # (len(joints),) rad
    not_fitted: dict  # joint index -> why its offset is not fitted
    name: str = NAME

    @classmethod
    def zero(cls, data: PointData, estimate_mount: bool) -> "JointOffsets":
        if data.joints_rad is None:
            raise ValueError("the readings are Cartesian poses, not joint angles with a URDF (poses.csv q1..qN)")
        joints, held = identifiable(data.robot.revolute, data.setup, estimate_mount)
        return cls(joints, np.zeros(len(joints)), held)

    @property
    def size(self) -> int:
        return len(self.joints)

    def moved(self, x) -> "JointOffsets":
        return replace(self, values=self.values + np.asarray(x, float))

    def joints_rad(self, data: PointData) -> np.ndarray:
        """(N, dof) the corrected joint angles."""
        out = np.array(data.joints_rad, dtype=float)
        out[:, list(self.joints)] -= self.values
        return out

    def readings(self, data: PointData) -> np.ndarray:
        """(N, 4, 4) effector_in_base of the corrected joint angles."""
        return data.robot.effector_in_base_m(self.joints_rad(data))

    def target_points(self, points_m) -> np.ndarray:
        return np.asarray(points_m, float)

    def apply(self, data: PointData) -> PointData:
        """``data`` with its joint angles corrected and its readings their kinematics."""
        return replace(data, effector_in_base=self.readings(data), joints_rad=self.joints_rad(data))

    def parameters(self) -> dict:
        return {
            "joints": [joint_name(j) for j in self.joints],
            "offsets_deg": np.degrees(self.values),
            "not_fitted": {joint_name(j): why for j, why in sorted(self.not_fitted.items())},
        }

    def sigmas(self, sigma) -> dict:
        """The 1σ of the offsets (``sigma``: (size,) rad), named as `parameters` names them."""
        return {"offsets_deg": np.degrees(np.asarray(sigma, float))}


def sensor_position_growth(information, poses_size: int, fitted=None) -> float:
    """How many times the sensor position's 1σ (root of the trace of its 3×3 covariance, m) grows
    when the arm parameters ``fitted`` (indices into the block after the first ``poses_size``
    parameters of ``information`` (p, p), the total Fisher information of a fit: sensor rotation,
    translation, then the mount's where estimated; None: every one) are estimated beside the sensor
    and the mount instead of held at their values: 1 where the poses tell them apart from the sensor,
    large where a change of the sensor does nearly what they do (an offset whose joint axis barely
    moves over the poses)."""
    information = np.asarray(information, float)
    arm = range(information.shape[-1] - poses_size) if fitted is None else fitted
    kept = [*range(poses_size), *(poses_size + int(k) for k in arm)]
    held = np.linalg.inv(information[:poses_size, :poses_size])[3:6, 3:6]
    estimated = np.linalg.inv(information[np.ix_(kept, kept)])[3:6, 3:6]
    return float(np.sqrt(np.trace(estimated) / np.trace(held)))
