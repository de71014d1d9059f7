"""The URDF model against the MRROC++ closed form (shared/thesis/IRP6-KINEMATICS.md)."""

import numpy as np
import pinocchio as pin
import pytest

from spotcal.core.robot import load_robot, urdf_path

A2, A3, D5, TOOL = 0.455, 0.67, 0.19, 0.25


def closed_form_effector(q, d0=0.0):
    """effector_in_base from the controller's closed form, pedestal joint order."""
    t1, t2 = q[0], q[1]
    t3 = q[2] + t2 + np.pi / 2
    t4 = q[3] + t3
    t5, t6 = q[4], q[5]
    s = np.sin([0, t1, t2, t3, t4, t5, t6])
    c = np.cos([0, t1, t2, t3, t4, t5, t6])
    n = [
        (c[1] * s[4] * c[5] + s[1] * s[5]) * c[6] + c[1] * c[4] * s[6],
        (s[1] * s[4] * c[5] - c[1] * s[5]) * c[6] + s[1] * c[4] * s[6],
        c[4] * c[5] * c[6] - s[4] * s[6],
    ]
    o = [
        -(c[1] * s[4] * c[5] + s[1] * s[5]) * s[6] + c[1] * c[4] * c[6],
        -(s[1] * s[4] * c[5] - c[1] * s[5]) * s[6] + s[1] * c[4] * c[6],
        -c[4] * c[5] * s[6] - s[4] * c[6],
    ]
    a = [c[1] * s[4] * s[5] - s[1] * c[5], s[1] * s[4] * s[5] + c[1] * c[5], c[4] * s[5]]
    reach = A2 * c[2] + A3 * c[3] + D5 * c[4]
    p = [c[1] * reach, s[1] * reach + d0, -A2 * s[2] - A3 * s[3] - D5 * s[4]]
    flange = np.eye(4)
    flange[:3, 0], flange[:3, 1], flange[:3, 2], flange[:3, 3] = n, o, a, p
    tool = np.eye(4)
    tool[2, 3] = TOOL
    return flange @ tool


def test_documented_example_pose():
    robot = load_robot(str(urdf_path("irp6p")))
    effector = robot.effector_in_base([0, -np.pi / 2, 0, 0, 0, 0])
    # flange at (0.86, 0, 0.455) with a = (0, 1, 0); the tool adds 0.25 along a
    np.testing.assert_allclose(effector.translation_m, [0.86, 0.25, 0.455], atol=1e-12)
    np.testing.assert_allclose(effector.rotation, [[0, 1, 0], [0, 0, 1], [1, 0, 0]], atol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_pedestal_matches_closed_form(seed):
    robot = load_robot(str(urdf_path("irp6p")))
    q = np.random.default_rng(seed).uniform(robot.lower_limits, robot.upper_limits)
    q[4] = np.clip(q[4], -np.pi, np.pi)
    np.testing.assert_allclose(robot.effector_in_base(q).matrix, closed_form_effector(q), atol=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_track_adds_d0_along_base_y(seed):
    robot = load_robot(str(urdf_path("irp6ot")))
    assert robot.dof == 7
    q = np.random.default_rng(seed).uniform(robot.lower_limits, robot.upper_limits)
    np.testing.assert_allclose(robot.effector_in_base(q).matrix, closed_form_effector(q[1:], d0=q[0]), atol=1e-12)


def test_wrong_joint_count_is_named():
    robot = load_robot(str(urdf_path("irp6p")))
    with pytest.raises(ValueError, match="expected 6 joint angles"):
        robot.effector_in_base([0, 0, 0])


@pytest.mark.parametrize("seed", range(3))
def test_jacobian_is_the_effector_motion_in_its_own_frame(seed):
    """A joint step dq moves the effector to effector_in_base(q) * exp6(J dq) (LOCAL frame)."""
    robot = load_robot(str(urdf_path("irp6p")))
    q = np.random.default_rng(seed).uniform(-1.5, 1.5, robot.dof)
    jacobian, step = robot.jacobian(q), 1e-6
    here = robot.effector_in_base(q).se3
    for joint in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[joint] = step
        ahead, behind = (robot.effector_in_base(q + s * dq).se3 for s in (1, -1))
        motion = (pin.log6(here.inverse() * ahead).vector - pin.log6(here.inverse() * behind).vector) / (2 * step)
        assert np.allclose(motion, jacobian[:, joint], atol=1e-8)
