"""The simulated arm: inverse kinematics on the IRp-6 model and what the controller reports."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from ..core.robot import Robot, load_robot, urdf_path
from ..core.transforms import Transform
from .reach import out_of_reach

URDF = "irp6p"
# The wrist roll (wrist_v) is unlimited in the URDF; one turn either way is all the planner needs.
_ROLL_LIMIT_RAD = np.pi
IK_TOLERANCE = 1e-10  # residual norm of log6 (m, rad) counted as an exact solution


def lab_robot() -> Robot:
    return load_robot(str(urdf_path(URDF)))


def _bounds(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    lower, upper = robot.lower_limits.copy(), robot.upper_limits.copy()
    lower[4], upper[4] = max(lower[4], -_ROLL_LIMIT_RAD), min(upper[4], _ROLL_LIMIT_RAD)
    return lower, upper


def solve_ik(robot: Robot, effector_in_base: Transform, starts_rad) -> np.ndarray | None:
    """Joint angles within limits reaching ``effector_in_base`` exactly, or None.

    `search_ik` from each start in turn; not tried at all for a pose the closed form proves out of
    reach (`spotcal.sim.reach`), where it could only fail, slowly.
    """
    if out_of_reach(robot, effector_in_base, *_bounds(robot)):
        return None
    return search_ik(robot, effector_in_base, starts_rad)


def search_ik(robot: Robot, effector_in_base: Transform, starts_rad) -> np.ndarray | None:
    """Bounded least squares on the SE(3) log error, tried from each start in turn.

    The residual is r(q) = log6(target⁻¹ · FK(q)); its Jacobian is exact, Jlog6(target⁻¹ · FK(q))
    times the effector's LOCAL frame Jacobian, where finite differences cost six more
    kinematics per step and more than half the time.
    """
    target_inv = effector_in_base.se3.inverse()
    lower, upper = _bounds(robot)

    def residual(q):
        return pin.log6(target_inv * robot.effector_in_base(q).se3).vector

    def jacobian(q):
        local = robot.jacobian(q)
        return pin.Jlog6(target_inv * robot.effector_in_base(q).se3) @ local

    for q0 in starts_rad:
        q0 = np.clip(q0, lower + 1e-6, upper - 1e-6)
        fit = least_squares(residual, q0, jac=jacobian, bounds=(lower, upper), xtol=1e-15, ftol=1e-15, gtol=1e-15)
        if np.linalg.norm(fit.fun) < IK_TOLERANCE and robot.within_limits(fit.x):
            return fit.x
    return None


def random_starts(robot: Robot, rng: np.random.Generator, count: int) -> list[np.ndarray]:
    lower, upper = _bounds(robot)
    return [rng.uniform(lower, upper) for _ in range(count)]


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
