"""The closed-form reach test that spares the IK search its hopeless starts (`spotcal.core.reach`)."""

import numpy as np
import pytest

from spotcal.core import kinematics, reach
from spotcal.core.camera import Camera
from spotcal.core.lab import LAB_CAMERA_IN_BASE
from spotcal.core.robot import load_robot, urdf_path
from spotcal.plan import candidates as C
from spotcal.session.model import Detection, Plate
from spotcal.sim import arm


@pytest.fixture(scope="module")
def robot():
    return arm.lab_robot()


def _wrapped(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def test_one_closed_form_branch_is_the_joint_angles_of_any_pose(robot):
    lower, upper = kinematics.joint_bounds(robot)
    rng = np.random.default_rng(1)
    for q in rng.uniform(lower, upper, (300, 6)):
        pose = robot.effector_in_base(q)
        solutions = reach.branches(reach.chain_of(robot), pose)
        if solutions is None:
            continue
        assert min(np.abs(_wrapped(s - q)).max() for s in solutions) < 1e-9
        assert not reach.out_of_reach(robot, pose, lower, upper)


def test_only_the_irp6p_chain_is_judged():
    assert reach.chain_of(arm.lab_robot()) is not None
    track = load_robot(str(urdf_path("irp6ot")))
    assert reach.chain_of(track) is None
    assert not reach.out_of_reach(track, track.effector_in_base(np.zeros(track.dof)), [-9] * 7, [9] * 7)


def test_a_pose_called_out_of_reach_is_one_the_search_never_solves(robot):
    """The planner's own placements (many of them out of reach), with the planner's IK starts: where
    the closed form says no, the search from every start fails too; and it says no to most failures
    (random starts also miss some reachable poses, which it rightly leaves to the search)."""
    cell = C.Cell(robot, Camera(), Plate(), Detection(), LAB_CAMERA_IN_BASE)
    rng = np.random.default_rng(4)
    judged, failed = 0, 0
    while failed < 40:
        placement = C._random_placement(cell, rng)
        target = C.target_pose(cell, *placement)
        if C.view_problem(cell, target) is not None:
            continue
        starts = kinematics.random_starts(robot, rng, 3)
        solved = kinematics.search_ik(robot, target, starts) is not None
        said_no = reach.out_of_reach(robot, target, *kinematics.joint_bounds(robot))
        assert not (said_no and solved)
        failed += not solved
        judged += said_no
    assert judged >= 0.5 * failed
