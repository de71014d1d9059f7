"""Inverse kinematics on a `spotcal.core.robot.Robot`: joint angles within limits that put the
effector exactly at a pose (`solve_ik`), and random starts for the search (`random_starts`)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares

from .reach import out_of_reach
from .robot import Robot
from .transforms import Transform

# The wrist roll (wrist_v) is unlimited in the URDF; one turn either way is all the planner needs.
_ROLL_LIMIT_RAD = np.pi
IK_TOLERANCE = 1e-10  # residual norm of log6 (m, rad) counted as an exact solution


def joint_bounds(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) joint angles the search keeps to: the URDF's, the wrist roll within one turn."""
    lower, upper = robot.lower_limits.copy(), robot.upper_limits.copy()
    lower[4], upper[4] = max(lower[4], -_ROLL_LIMIT_RAD), min(upper[4], _ROLL_LIMIT_RAD)
    return lower, upper


def solve_ik(robot: Robot, effector_in_base: Transform, starts_rad) -> np.ndarray | None:
    """Joint angles within limits reaching ``effector_in_base`` exactly, or None.

    `search_ik` from each start in turn; not tried at all for a pose the closed form proves out of
    reach (`spotcal.core.reach`), where it could only fail, slowly.
    """
    if out_of_reach(robot, effector_in_base, *joint_bounds(robot)):
        return None
    return search_ik(robot, effector_in_base, starts_rad)


def search_ik(robot: Robot, effector_in_base: Transform, starts_rad) -> np.ndarray | None:
    """Bounded least squares on the SE(3) log error, tried from each start in turn.

    The residual is r(q) = log6(target⁻¹ · FK(q)); its Jacobian is exact, Jlog6(target⁻¹ · FK(q))
    times the effector's LOCAL frame Jacobian, where finite differences cost six more
    kinematics per step and more than half the time.
    """
    target_inv = effector_in_base.se3.inverse()
    lower, upper = joint_bounds(robot)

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
    """``count`` joint angle vectors uniform within `joint_bounds`."""
    lower, upper = joint_bounds(robot)
    return [rng.uniform(lower, upper) for _ in range(count)]
