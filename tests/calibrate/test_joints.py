"""Joint-angle offsets (`spotcal.calibrate.joints`): which offsets the data can tell apart, and the
model in the engine on the IRp-6 twin's lab geometry (thesis §5.3 names uncalibrated kinematics
as a limit of its method)."""

import numpy as np
import pytest

from spotcal.calibrate.joints import JointOffsets, identifiable, sensor_position_growth
from spotcal.calibrate.observations import first_effector_per_pose, first_joints_per_pose
from spotcal.calibrate.point_pipeline import calibrate_points
from spotcal.calibrate.points import PointData
from spotcal.calibrate.uncertainty import data_information
from spotcal.calibrate.weighting import NoiseModel
from spotcal.core.camera import Camera, project_px
from spotcal.session.load import load_session
from spotcal.sim.arm import lab_robot
from spotcal.sim.options import Options
from spotcal.sim.scenarios import lab

OFFSETS_DEG = (0.04, -0.08, 0.06, 0.09, -0.05, 0.07)


@pytest.mark.parametrize(
    "setup, estimate_mount, fitted",
    [
        ("eye_to_hand", True, (1, 2, 3, 4)),
        ("eye_to_hand", False, (1, 2, 3, 4, 5)),
        ("eye_in_hand", True, (1, 2, 3, 4)),
        ("eye_in_hand", False, (0, 1, 2, 3, 4)),
    ],
)
def test_the_first_and_last_offsets_are_fitted_only_where_the_unknown_that_absorbs_them_is_stated(
    setup, estimate_mount, fitted
):
    joints, held = identifiable([True] * 6, setup, estimate_mount)
    assert joints == fitted and sorted(held) == sorted(set(range(6)) - set(fitted))


def test_a_sliding_joints_offset_is_not_fitted():
    """irp6ot's q1 is its track, in metres: an offset there is a length, not an angle."""
    track = lab_robot().revolute.tolist()
    assert track == [True] * 6
    joints, held = identifiable([False, *track], "eye_in_hand", estimate_mount=False)
    assert joints == (1, 2, 3, 4, 5) and "sliding" in held[0]


def test_the_first_offset_is_a_fixed_turn_of_the_base_and_the_last_one_of_the_flange():
    """Why `identifiable` leaves them out: FK(q + d e1) = L · FK(q) and FK(q + d e6) = FK(q) · R,
    with L and R the same at every pose, so the sensor or the mount takes them up exactly."""
    robot, rng = lab_robot(), np.random.default_rng(5)
    q = rng.uniform(-1, 1, (6, robot.dof))
    readings = robot.effector_in_base_m(q)
    for joint, side in ((0, "left"), (robot.dof - 1, "right")):
        moved = q.copy()
        moved[:, joint] += np.radians(0.5)
        turned = robot.effector_in_base_m(moved)
        fixed = turned @ np.linalg.inv(readings) if side == "left" else np.linalg.inv(readings) @ turned
        assert np.allclose(fixed, fixed[0], atol=1e-12), side
        assert not np.allclose(fixed[0], np.eye(4))


def test_the_stage_reads_the_joints_the_readings_are_the_kinematics_of(make_session):
    session = load_session(make_session("lab", 8, poses=3, frames=2))
    robot, joints = first_joints_per_pose(session)
    effector = first_effector_per_pose(session)
    assert sorted(joints) == sorted(effector) == session.poses
    for pose, q in joints.items():
        assert np.allclose(robot.effector_in_base_m(q[None])[0], effector[pose], atol=1e-12)


def test_cartesian_readings_give_no_joint_model(make_session):
    session = load_session(make_session("lab", 8, poses=3, frames=2))
    session.frames["x"] = 0.0  # a poses.csv with x..qw: the controller's own readings
    for column in ("y", "z", "qx", "qy", "qz", "qw"):
        session.frames[column] = 0.0
    assert first_joints_per_pose(session) is None


def twin_data(seed: int, poses: int = 30, pixel_px: float = 0.05) -> tuple[PointData, object]:
    """The lab twin's poses with offsets on the reported joints, the dots' images projected with
    noise instead of rendered (the engine alone, not the detector)."""
    scenario = lab(Camera(), seed, Options(poses=poses, joint_offsets_deg=OFFSETS_DEG))
    rng, robot = np.random.default_rng(seed), lab_robot()
    dots = scenario.plate.dots_in_plate_m
    joints = np.stack([p.q_reported_rad for p in scenario.poses])
    pixels = np.stack([project_px(scenario.camera, p.plate_in_camera.apply(dots)) for p in scenario.poses])
    data = PointData(
        poses=np.arange(poses),
        effector_in_base=robot.effector_in_base_m(joints),
        pixels_px=pixels + rng.normal(0, pixel_px, pixels.shape),
        frames=np.ones(poses, int),
        target_points_m=dots,
        target_frame="plate",
        pixel_px=pixel_px,
        joints_rad=joints,
        robot=robot,
    )
    return data, scenario


def test_readings_without_offsets_are_the_robots_kinematics_of_the_reported_joints():
    data, _ = twin_data(2, poses=5)
    zero = JointOffsets.zero(data, estimate_mount=False)
    assert np.allclose(zero.readings(data), data.effector_in_base, atol=1e-12)
    moved = zero.moved(np.radians([0.1, 0, 0, 0, 0]))
    assert np.allclose(moved.joints_rad(data)[:, 1], data.joints_rad[:, 1] - np.radians(0.1))


def test_the_sensor_position_grows_only_where_an_arm_parameter_does_what_the_sensor_does():
    """Information (7, 7) on the sensor (rotation, translation) and one arm parameter: apart from the
    sensor it costs nothing; correlated at r with the sensor's x, that variance grows by 1 / (1 − r²)."""
    information = np.eye(7)
    assert sensor_position_growth(information, 6) == pytest.approx(1.0)
    r = 0.8
    information[3, 6] = information[6, 3] = r
    assert sensor_position_growth(information, 6) == pytest.approx(np.sqrt((1 / (1 - r**2) + 2) / 3))
    assert sensor_position_growth(information, 6, fitted=[]) == pytest.approx(1.0)


def test_a_shoulder_offset_is_told_from_the_camera_only_by_the_column_turning_between_poses():
    """The second joint's axis is horizontal through the base origin, turned by q1 alone: at poses
    with one q1 its offset is a fixed turn of everything the arm holds, which camera_in_base takes
    up (docs/calibration.md, "On the twin: the arm models")."""
    data, scenario = twin_data(4, poses=12)
    noise = NoiseModel(0.05, 0.0, 2e-4, np.radians(0.02))

    def growth(data):
        offsets = JointOffsets.zero(data, estimate_mount=False)
        information = data_information(
            data, scenario.camera_in_base, scenario.plate.in_effector, scenario.camera, noise, False, offsets
        ).sum(axis=0)
        return sensor_position_growth(information, 6, fitted=[offsets.joints.index(1)])

    still = data.joints_rad.copy()
    still[:, 0] = still[:, 0].mean()
    one_column = PointData(
        **{**vars(data), "joints_rad": still, "effector_in_base": data.robot.effector_in_base_m(still)}
    )
    spread, fixed = growth(data), growth(one_column)
    assert 1.05 < spread < 10 and fixed > 1e3


@pytest.mark.slow
def test_planted_joint_offsets_are_chosen_and_recovered_within_2_sigma():
    data, scenario = twin_data(3)
    found = calibrate_points("twin", data, scenario.camera, scenario.plate.in_effector, True, bootstrap_samples=0)
    arm = found.arm
    assert arm["name"] == "joint_offsets", arm["why"]
    entry = arm["models"]["joint_offsets"]
    assert entry["parameters"]["joints"] == ["q2", "q3", "q4", "q5", "q6"]
    assert set(entry["parameters"]["not_fitted"]) == {"q1"}
    z = (np.asarray(entry["parameters"]["offsets_deg"]) - OFFSETS_DEG[1:]) / entry["sigma"]["offsets_deg"]
    assert (np.abs(z) < 2).all(), z
