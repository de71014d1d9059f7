"""The general planner (spotcal.plan.general) on synthetic board rigs of both setups: its candidate
tests (in view, depth, tilt, hull, table) and its information, the engine's."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from spotcal.calibrate.arm import ArmCorrection
from spotcal.calibrate.synthetic import board_points, random_rig
from spotcal.calibrate.uncertainty import camera_covariance, pose_information
from spotcal.calibrate.weighting import NoiseModel
from spotcal.plan import general as G
from spotcal.plan.information import prior_information
from spotcal.plan.planner import greedy, sigma_curve

NOISE = NoiseModel(0.1, 0.02, 2e-4, np.radians(0.02))
SETUPS = ("eye_to_hand", "eye_in_hand")


def rig_and_scene(setup, target_type="chessboard", cartesian=True, seed=0):
    rig = random_rig(setup, np.random.default_rng(seed), poses=10, target_points_m=board_points(6, 4, 0.03))
    scene = G.scene_of(
        setup,
        rig.camera,
        rig.sensor.matrix,
        rig.mount.matrix,
        rig.target_points_m,
        target_type,
        rig.effector_in_base,
        cartesian,
    )
    return rig, scene


def moved_target(rig, scene, index, turn=np.eye(3), shift_m=np.zeros(3)):
    """The arm pose putting the target of pose ``index`` at target_in_camera · (turn, shift)."""
    view = G.target_in_camera(scene, rig.effector_in_base[index])[0]
    move = np.eye(4)
    move[:3, :3], move[:3, 3] = turn, shift_m
    wanted = view @ move
    chain = rig.sensor.matrix @ wanted @ np.linalg.inv(rig.mount.matrix)
    return chain if scene.setup == "eye_to_hand" else np.linalg.inv(chain)


@pytest.mark.parametrize("setup", SETUPS)
def test_the_recorded_poses_pass_every_test(setup):
    rig, scene = rig_and_scene(setup)
    assert G.view_problems(scene, rig.effector_in_base) == [None] * 10
    assert scene.needed == 24 and scene.depth_m[0] < 0.8 < scene.depth_m[1]


@pytest.mark.parametrize("setup", SETUPS)
def test_a_target_out_of_view_too_far_or_too_tilted_is_refused(setup):
    rig, scene = rig_and_scene(setup, cartesian=False)
    view = G.target_in_camera(scene, rig.effector_in_base[0])[0]
    aside = moved_target(rig, scene, 0, shift_m=view[:3, :3].T @ [2.0, 0, 0])
    assert "points in view" in G.view_problems(scene, aside)[0]
    farther = moved_target(rig, scene, 0, shift_m=view[:3, :3].T @ (view[:3, 3] * 0.8))
    assert "outside the" in G.view_problems(scene, farther)[0] and "m seen" in G.view_problems(scene, farther)[0]
    centre = rig.target_points_m.mean(axis=0)
    turn = Rotation.from_rotvec([np.radians(scene.max_tilt_deg + 15), 0, 0]).as_matrix()
    tilted = moved_target(rig, scene, 0, turn, centre - turn @ centre)
    said = G.view_problems(scene, tilted)[0]
    assert said is not None and ("tilted" in said or "in view" in said)


def test_a_charuco_board_may_show_part_of_its_corners():
    rig, scene = rig_and_scene("eye_to_hand", target_type="charuco")
    assert scene.needed == 4
    view = G.target_in_camera(scene, rig.effector_in_base[0])[0]
    assert G.in_view(scene, rig.effector_in_base[:1]).sum() == 24
    # half the board out of the image: still a usable ChArUco view, its information smaller
    width_m = 0.8 * rig.camera.width / rig.camera.fx
    for step in np.linspace(0, width_m, 40):
        half = moved_target(rig, scene, 0, shift_m=view[:3, :3].T @ [step, 0, 0])
        if 4 <= G.in_view(scene, half).sum() < 24:
            break
    assert 4 <= G.in_view(scene, half).sum() < 24
    part = G.information(scene, half, 1, NOISE, False)[0]
    whole = pose_information(half, 1, rig.sensor, rig.mount, rig.camera, rig.target_points_m, NOISE)[0]
    assert np.linalg.eigvalsh(whole - part).min() > -1e-6 * np.abs(whole).max() and np.trace(part) < np.trace(whole)


def test_cartesian_candidates_stay_within_the_hull_and_its_margin():
    rig, scene = rig_and_scene("eye_to_hand")
    assert scene.hull is not None
    far = rig.effector_in_base[0].copy()
    far[:3, 3] += [5.0, 0, 0]
    assert "hull" in G.view_problems(scene, far)[0]


def test_below_the_lowest_recorded_point_is_the_table():
    rig, scene = rig_and_scene("eye_in_hand", cartesian=False)
    lowered = G.Scene(**{**scene.__dict__, "table_z_m": scene.table_z_m + 10.0})
    assert "table" in G.view_problems(lowered, rig.effector_in_base[0])[0]


@pytest.mark.parametrize("setup", SETUPS)
def test_the_information_is_the_engines_for_a_whole_view(setup):
    rig, scene = rig_and_scene(setup)
    ours = G.information(scene, rig.effector_in_base, 3, NOISE, True)
    engine = pose_information(
        rig.effector_in_base, 3, rig.sensor, rig.mount, rig.camera, rig.target_points_m, NOISE, True, setup
    )
    np.testing.assert_allclose(ours, engine, rtol=1e-9, atol=1e-9 * np.abs(engine).max())


@pytest.mark.parametrize("setup", SETUPS)
def test_the_planner_picks_usable_candidates_that_lower_the_predicted_sigma(setup):
    rig, scene = rig_and_scene(setup)
    pool = G.sample(scene, rig.effector_in_base, 30, np.random.default_rng(1))
    assert len(pool) >= 10
    poses = np.stack([c.effector_in_base.matrix for c in pool])
    assert G.view_problems(scene, poses) == [None] * len(pool)
    have = G.information(scene, rig.effector_in_base[:4], 1, NOISE, False)
    offer = G.information(scene, poses, 1, NOISE, False)
    chosen = greedy(prior_information(6) + have.sum(axis=0), offer, 5)
    curve = sigma_curve(prior_information(6), np.concatenate([have, offer[chosen]]))
    assert (np.diff(curve["tx_mm"].to_numpy()) <= 1e-12).all() and curve["tx_mm"].iloc[-1] < curve["tx_mm"].iloc[3]


@pytest.mark.parametrize("setup", SETUPS)
def test_with_the_calibrations_arm_model_the_sensor_is_predicted_less_sure(setup):
    """The arm's parameters estimated beside the sensor and the mount (as the fit does) can only widen
    the sensor's predicted covariance: its block of the inverse of a larger information matrix."""
    rig, scene = rig_and_scene(setup)
    arm = ArmCorrection.zero("affine", rig.effector_in_base)  # at zero: the same readings, only more unknowns
    plain = camera_covariance(
        G.information(scene, rig.effector_in_base, 1, NOISE, True).sum(axis=0) + prior_information(12)
    )
    with_arm = G.information(scene, rig.effector_in_base, 1, NOISE, True, arm)
    assert with_arm.shape[-1] == 12 + 9
    wider = camera_covariance(with_arm.sum(axis=0) + prior_information(21)) - plain
    assert np.linalg.eigvalsh(wider).min() > -1e-9 * np.abs(plain).max() and np.trace(wider) > 0
