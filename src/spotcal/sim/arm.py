"""The simulated arm: the lab's IRp-6 model, what its controller reports (repeatability, offsets) and
its links' points for drawing (inverse kinematics: `spotcal.core.kinematics`)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..core.robot import Robot, load_robot, urdf_path
from ..core.transforms import Transform

URDF = "irp6p"


def lab_robot() -> Robot:
    return load_robot(str(urdf_path(URDF)))


def _moved(pose: Transform, rotvec_rad, translation_m) -> Transform:
    """``pose`` moved in its own frame: turned about its origin, shifted along its own axes."""
    delta = Transform.from_rotation_translation(
        Rotation.from_rotvec(rotvec_rad).as_matrix(), translation_m, pose.child, pose.child
    )
    return pose @ delta


def perturb(pose: Transform, rng: np.random.Generator, sigma_m: float, sigma_deg: float) -> Transform:
    """``pose`` moved by a Gaussian translation (sigma_m per axis) and rotation (sigma_deg per axis)."""
    return _moved(pose, rng.normal(0, np.radians(sigma_deg), 3), rng.normal(0, sigma_m, 3))


def offset_by(pose: Transform, rng: np.random.Generator, distance_m: float, angle_deg: float) -> Transform:
    """``pose`` moved by exactly ``distance_m`` and turned by exactly ``angle_deg`` in random directions."""
    direction, axis = rng.normal(size=3), rng.normal(size=3)
    return _moved(
        pose, np.radians(angle_deg) * axis / np.linalg.norm(axis), distance_m * direction / np.linalg.norm(direction)
    )


GRIPPER_LENGTH_M = 0.06


def arm_points_in_base(robot: Robot, q_rad) -> np.ndarray:
    """Joint origins, the effector and the gripper tip (8 x 3, metres) for drawing the arm."""
    effector = robot.effector_in_base(q_rad)  # also updates every joint placement in robot.data
    joints = [np.array(robot.data.oMi[j].translation) for j in range(1, robot.model.njoints)]
    tip = effector.apply([0, 0, GRIPPER_LENGTH_M])[0]
    return np.array([*joints, effector.translation_m, tip])
