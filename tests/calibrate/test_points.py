"""The general engine: M target points per pose, any missing, both setups, on rigs with known truth."""

import json
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
import yaml

from spotcal.calibrate import closed_forms as cf
from spotcal.calibrate.arm import ArmCorrection
from spotcal.calibrate.outputs import write_point_outputs
from spotcal.calibrate.point_pipeline import (
    HAND_EYE_LOO_POSES,
    REPROJECTION,
    calibrate_points,
    to_target_scale,
    unvalidated,
)
from spotcal.calibrate.points import MOUNT_PARENT, point_data, unseen_poses
from spotcal.calibrate.refine import Linearised, Model, local_error, refine, rows
from spotcal.calibrate.robust import reject_bad_poses
from spotcal.calibrate.synthetic import board_points, random_rig, synthetic_point_data
from spotcal.calibrate.uncertainty import covariance
from spotcal.calibrate.validation import leave_one_out, leave_one_out_each, noise_fixed_refit
from spotcal.calibrate.weighting import NoiseModel, Whitening, estimate_noise, fit_with_noise, robot_jacobians
from spotcal.core.errors import SessionError
from spotcal.core.parallel import cores
from spotcal.core.transforms import Transform

SETUPS = ["eye_to_hand", "eye_in_hand"]
EXACT = NoiseModel(0.0)
ARM = NoiseModel(0.0, 0.1, 2e-4, np.radians(0.02))  # a ChArUco detector's 0.1 px, a good arm's repeatability


def exact_rig(setup, seed=1, poses=12):
    rig = random_rig(setup, np.random.default_rng(seed), poses=poses)
    return rig, synthetic_point_data(rig, EXACT, np.random.default_rng(seed + 100))


def errors(estimate, rig):
    """(sensor mm, deg, mount mm, deg) from the truth."""
    (st, sa), (mt, ma) = estimate.sensor.distance_to(rig.sensor), estimate.mount.distance_to(rig.mount)
    return st * 1e3, sa, mt * 1e3, ma


@pytest.mark.parametrize("setup", SETUPS)
@pytest.mark.parametrize("method", [*cf.HAND_EYE, *cf.ROBOT_WORLD])
def test_every_closed_form_recovers_an_exact_rig(setup, method):
    rig, data = exact_rig(setup)
    estimate = cf.closed_forms(data, rig.camera, names=[method])[method]
    assert (estimate.sensor.child, estimate.sensor.parent) == (
        "camera",
        "base" if setup == "eye_to_hand" else "effector",
    )
    assert np.allclose(errors(estimate, rig), 0, atol=1e-6)


@pytest.mark.parametrize("setup", SETUPS)
def test_the_classic_inversion_mistakes_are_far_off(setup):
    """OpenCV's "gripper2base" is chain⁻¹ in both setups (closed_forms' comment); passing the robot
    reading as it is in the eye-to-hand setup, or inverted in the eye-in-hand one, is the classic
    bug, and so is reading solvePnP's pose the wrong way round."""
    rig, data = exact_rig(setup)
    views = cf.view_poses(data, rig.camera)
    right = cf.hand_eye(data.chain, views, cf.HAND_EYE["hand_eye_park"])
    swapped = cf.hand_eye(np.linalg.inv(data.chain), views, cf.HAND_EYE["hand_eye_park"])
    camera_first = cf.hand_eye(data.chain, np.linalg.inv(views), cf.HAND_EYE["hand_eye_park"])
    assert np.allclose(right, rig.sensor.matrix, atol=1e-6)
    for wrong in (swapped, camera_first):
        assert np.linalg.norm(wrong[:3, 3] - rig.sensor.translation_m) > 0.05
    sensor, mount = cf.robot_world_hand_eye(np.linalg.inv(data.chain), views, cf.ROBOT_WORLD["robot_world_shah"])
    assert np.linalg.norm(sensor[:3, 3] - rig.sensor.translation_m) > 0.05


def test_view_poses_skip_views_with_too_few_points_and_solve_a_non_planar_target():
    rng = np.random.default_rng(4)
    cube = np.array([[x, y, z] for x in (0, 0.1) for y in (0, 0.1) for z in (0, 0.05)])
    rig = random_rig("eye_to_hand", rng, poses=8, target_points_m=cube)
    data = synthetic_point_data(rig, EXACT, rng)
    data.pixels_px[3, 3:] = np.nan  # three points left
    views = cf.view_poses(data, rig.camera)
    assert not cf.is_planar(cube) and np.isnan(views[3]).all() and np.isfinite(np.delete(views, 3, axis=0)).all()
    estimate = cf.closed_forms(data, rig.camera)["hand_eye_daniilidis"]
    assert 3 not in estimate.poses_used and np.allclose(errors(estimate, rig), 0, atol=1e-6)


def test_points_csv_is_averaged_per_pose_and_point_with_its_frame_scatter():
    effector = {7: np.eye(4), 9: np.eye(4)}
    table = pd.DataFrame(
        [
            [0, 7, 0, 10.0, 20.0],
            [1, 7, 0, 10.2, 20.2],
            [0, 7, 1, 30.0, 40.0],
            [1, 7, 1, 30.2, 40.2],
            [2, 9, 1, 50.0, 60.0],
        ],
        columns=["frame", "pose", "point", "u", "v"],
    )
    data = point_data(table, effector, board_points(2, 1, 0.03), "eye_in_hand")
    assert data.poses.tolist() == [7, 9] and data.frames.tolist() == [2, 1]
    np.testing.assert_allclose(data.pixels_px[0], [[10.1, 20.1], [30.1, 40.1]])
    assert np.isnan(data.pixels_px[1, 0]).all() and data.seen.tolist() == [[True, True], [False, True]]
    assert data.pixel_px == pytest.approx(0.2 / np.sqrt(2)) and data.points_in_camera_m is None  # sample 1σ of 2 frames


def test_joint_angles_go_with_their_pose_through_averaging_and_subsets():
    """The joint model (`calibrate.joints`) corrects the angles of the pose whose pixels it predicts."""
    table = pd.DataFrame(
        [[0, 9, 0, 1.0, 2.0], [1, 7, 0, 3.0, 4.0], [2, 7, 1, 5.0, 6.0]], columns=["frame", "pose", "point", "u", "v"]
    )
    joints = ("robot", {7: np.full(6, 0.7), 9: np.full(6, 0.9)})
    data = point_data(table, {7: np.eye(4), 9: np.eye(4)}, board_points(2, 1, 0.03), "eye_to_hand", joints=joints)
    assert data.robot == "robot" and np.allclose(data.joints_rad[:, 0], [0.7, 0.9])
    assert np.allclose(data.subset([1]).joints_rad, 0.9)
    assert point_data(table, {7: np.eye(4), 9: np.eye(4)}, board_points(2, 1, 0.03), "eye_to_hand").joints_rad is None


@pytest.mark.parametrize(
    "change, column, message",
    [(("point", 5), "point", "point id"), (("pose", 8), "pose", "not in poses.csv"), (("u", "n/a"), "u", "'u'")],
)
def test_points_csv_errors_name_the_row(change, column, message):
    table = pd.DataFrame([[0, 7, 0, 1.0, 2.0], [0, 7, 1, 3.0, 4.0]], columns=["frame", "pose", "point", "u", "v"])
    table[column] = table[column].astype(object)
    table.loc[1, change[0]] = change[1]
    with pytest.raises(SessionError, match=message) as error:
        point_data(table, {7: np.eye(4)}, board_points(2, 1, 0.03), "eye_to_hand")
    assert error.value.row == 2


def test_low_rank_whitening_is_the_dense_one():
    """`Whitening` past DENSE_ROWS: W Σ Wᵀ = I and log det Σ as the dense Cholesky factor gives."""
    rng = np.random.default_rng(3)
    diagonal, robot, levels = rng.uniform(0.1, 1, (3, 120)), rng.normal(size=(3, 120, 6)), rng.uniform(0.1, 2, 6)
    covariance_ = diagonal[:, :, None] * np.eye(120) + robot @ np.diag(levels**2) @ np.swapaxes(robot, 1, 2)
    low_rank = Whitening.of(diagonal, robot, levels)
    assert low_rank.matrix is None
    w = low_rank.whiten(np.broadcast_to(np.eye(120), (3, 120, 120)))
    np.testing.assert_allclose(
        w @ covariance_ @ np.swapaxes(w, 1, 2), np.broadcast_to(np.eye(120), (3, 120, 120)), atol=1e-9
    )
    np.testing.assert_allclose(low_rank.logdet, np.linalg.slogdet(covariance_)[1], rtol=1e-12)
    dense = Whitening.of(diagonal[:, :8], robot[:, :8], levels)
    assert dense.matrix is not None
    np.testing.assert_allclose(dense.logdet, np.linalg.slogdet(covariance_[:, :8, :8])[1], rtol=1e-12)


@pytest.mark.parametrize("setup", SETUPS)
@pytest.mark.parametrize("arm", [None, "target_scale", "affine_rotation"])
def test_the_models_jacobian_is_the_central_differences(setup, arm):
    rng = np.random.default_rng(3)
    rig = random_rig(setup, rng, poses=5)
    data = synthetic_point_data(rig, ARM, rng, missing=0.2, depth_m=1e-3)
    correction = None if arm is None else ArmCorrection.zero(arm, data.effector_in_base)
    model = Model(data, rig.camera, rig.sensor, rig.mount, True, True, correction)
    x = rng.normal(0, 0.05, model.size)  # away from the reference, where exp's left Jacobian is not I
    step = 1e-6
    central = [(model.values(x + step * e) - model.values(x - step * e)) / (2 * step) for e in np.eye(model.size)]
    central = np.stack(central, axis=-1)
    jacobian = model.jacobian(x)
    poses = slice(0, model.poses_size)
    np.testing.assert_allclose(jacobian[..., poses], central[..., poses], rtol=0, atol=1e-8 * np.abs(central).max())
    # an arm model's columns are forward differences (JACOBIAN_STEP)
    np.testing.assert_allclose(jacobian, central, rtol=0, atol=1e-6 * np.abs(central).max())
    assert np.all(jacobian[~model.mask] == 0)


@pytest.mark.parametrize("setup", SETUPS)
def test_a_refit_on_fewer_poses_is_the_levenberg_marquardt_one(setup):
    rng = np.random.default_rng(5)
    rig = random_rig(setup, rng, poses=14, target_points_m=board_points(5, 6, 0.02))
    data = synthetic_point_data(rig, ARM, rng, frames=3)
    start = cf.closed_forms(data, rig.camera, names=["hand_eye_park"])["hand_eye_park"]
    plain = refine(data, rig.camera, start.sensor, start.mount, True)
    ml, noise = estimate_noise(data, rig.camera, plain, 0.1)
    refits = [
        (
            Linearised.at(plain, data, rig.camera).refit,
            lambda d: refine(d, rig.camera, plain.sensor, plain.mount, True),
        ),
        (
            noise_fixed_refit(data, rig.camera, ml, noise),
            lambda d: fit_with_noise(d, rig.camera, ml.sensor, ml.mount, True, noise),
        ),
    ]
    for step, converged in refits:
        for i in range(len(data)):
            subset = data.subset(np.delete(np.arange(len(data)), i))
            sensor, mount, _ = step(subset)
            again = converged(subset)
            for m, deg in (sensor.distance_to(again.sensor), mount.distance_to(again.mount)):
                assert m < 1e-8 and np.radians(deg) < 1e-8


def noisy_rig(setup, seed, poses=15, noise=ARM, missing=0.0):
    rng = np.random.default_rng(seed)
    rig = random_rig(setup, rng, poses=poses)
    return rig, synthetic_point_data(rig, noise, rng, missing=missing)


def ml_fit(rig, data):
    start = cf.closed_forms(data, rig.camera, names=["hand_eye_park"])["hand_eye_park"]
    return reject_bad_poses(data, rig.camera, start.sensor, start.mount, True)


@pytest.mark.parametrize("setup", SETUPS)
def test_missing_points_drop_out_and_the_ml_fit_recovers_the_rig(setup):
    rig, data = noisy_rig(setup, 5, missing=0.3)
    kept, rejected, fit, noise = ml_fit(rig, data)
    assert rejected == [] and len(kept) == len(data)
    mask = rows(data, depth=False)[0]
    assert (fit.mask == mask).all() and (fit.residuals[~mask] == 0).all() and (fit.weighted_residuals[~mask] == 0).all()
    assert np.isnan(fit.residuals_px[~data.seen]).all() and np.isfinite(fit.residuals_px[data.seen]).all()
    sensor_mm, sensor_deg, mount_mm, mount_deg = errors(fit, rig)
    assert sensor_mm < 1.5 and sensor_deg < 0.1 and mount_mm < 1.5 and mount_deg < 0.1
    assert noise.robot_rotation_rad == pytest.approx(ARM.robot_rotation_rad, rel=0.6)


@pytest.mark.parametrize("setup", SETUPS)
def test_a_wrong_reading_is_rejected_with_its_reason(setup):
    rig, data = noisy_rig(setup, 6, poses=14, missing=0.1)
    readings = data.effector_in_base.copy()
    readings[4] = readings[4] @ np.r_[np.c_[np.eye(3), [0.02, 0, 0]], [[0, 0, 0, 1]]]  # 2 cm off
    kept, rejected, fit, _ = ml_fit(rig, replace(data, effector_in_base=readings))
    assert [r["pose"] for r in rejected] == [4] and "reprojection rms" in rejected[0]["reason"]
    assert "target points" in rejected[0]["reason"] and 4 not in kept
    assert errors(fit, rig)[0] < 1.5


@pytest.mark.slow
def test_the_ml_1sigma_covers_the_truth_in_both_setups():
    """The cluster-robust 1σ of the ML fit against its true error on 20 small rigs per setup
    (benchmarks/engine.py prints the coverage of the whole pipeline): nearly every component
    within 3σ, about 68 % within 1σ."""
    for setup in SETUPS:
        ratios = []
        for seed in range(20):
            rng = np.random.default_rng(200 + seed)
            rig = random_rig(setup, rng, poses=12, target_points_m=board_points(4, 3, 0.04))
            data = synthetic_point_data(rig, ARM, rng)
            start = cf.closed_forms(data, rig.camera, names=["hand_eye_park"])["hand_eye_park"]
            fit, _ = estimate_noise(data, rig.camera, refine(data, rig.camera, start.sensor, start.mount, True), 0.0)
            sigma = np.sqrt(np.diag(covariance(fit))[:6])
            ratios.append(np.abs(local_error(fit.sensor, rig.sensor)) / sigma)
        ratios = np.array(ratios)
        assert np.mean(ratios < 3) > 0.9, setup
        assert 0.45 < np.mean(ratios < 1) < 0.9, setup


@pytest.mark.parametrize("setup", SETUPS)
def test_leave_one_out_on_exact_observations_is_zero(setup):
    rig, data = exact_rig(setup, seed=7, poses=8)
    fit = refine(data, rig.camera, rig.sensor, rig.mount, True)
    held = leave_one_out(data, rig.camera, noise_fixed_refit(data, rig.camera, fit, NoiseModel(0.1, 0.1, 1e-4, 1e-4)))
    assert len(held) == data.seen.sum() and held["pose"].nunique() == 8
    assert held["error_px"].max() < 1e-6 and held["error_mm"].max() < 1e-6


def test_leave_one_out_sees_the_held_out_readings_error():
    """A held-out pose whose reading is off by 1 mm is predicted ~1 mm off (lateral) and no other."""
    rig, data = exact_rig("eye_to_hand", seed=8, poses=20)
    readings = data.effector_in_base.copy()
    readings[2, :3, 3] += readings[2, :3, :3] @ [1e-3, 0, 0]
    data = replace(data, effector_in_base=readings)
    fit = refine(data, rig.camera, rig.sensor, rig.mount, False)
    held = leave_one_out(
        data, rig.camera, lambda d: (refine(d, rig.camera, fit.sensor, fit.mount, False).sensor, fit.mount)
    )
    by_pose = held.groupby("pose")["error_mm"].median()
    assert 0.5 < by_pose[2] < 1.01 and by_pose.drop(2).max() < 0.15  # the others: 1/19 of its pull


@pytest.mark.slow
def test_depths_are_scaled_to_the_target_and_fitted_with_their_own_level():
    rng = np.random.default_rng(9)
    rig = random_rig("eye_to_hand", rng, poses=15)
    data = synthetic_point_data(rig, ARM, rng, depth_m=3e-4)
    scaled, scale = to_target_scale(
        replace(data, points_in_camera_m=data.points_in_camera_m * 1.002), cf.view_poses(data, rig.camera)
    )
    assert scale == pytest.approx(1 / 1.002, abs=2e-4)
    start = cf.closed_forms(scaled, rig.camera, names=["hand_eye_park"])["hand_eye_park"]
    plain = refine(scaled, rig.camera, start.sensor, start.mount, True)
    fit, noise = estimate_noise(scaled, rig.camera, plain, 0.0, depth=True)
    assert fit.depth and fit.residuals.shape == (15, 3 * 24) and noise.depth_m == pytest.approx(3e-4, rel=0.3)
    assert errors(fit, rig)[0] < 1.5


@pytest.mark.parametrize("setup", SETUPS)
def test_the_reading_error_turns_about_the_effector_origin_in_both_setups(setup):
    """reported = true @ error in both setups (`weighting.robot_jacobians`): a rotation error
    leaves a point at the effector's origin where it was, eye-in-hand too, where the camera rides
    on the effector; a shift moves it."""
    rig, data = exact_rig(setup, seed=10, poses=3)
    origin = np.eye(4) if setup == "eye_to_hand" else data.effector_in_base[0]
    points = replace(data, target_points_m=np.array([[0, 0, 0], [0.05, 0.05, 0]]), pixels_px=data.pixels_px[:, :2])
    mount = Transform.from_matrix(origin, "target", MOUNT_PARENT[setup])
    robot = robot_jacobians(points, rig.camera, rig.sensor, mount)  # pose 0: u0, v0, u1, v1 by rx..tz
    assert np.allclose(robot[0, :2, :3], 0, atol=1e-6) and np.abs(robot[0, :2, 3:]).max() > 100
    assert np.abs(robot[0, 2:, :3]).max() > 10  # a point 7 cm off the origin turns with the effector


@pytest.fixture(scope="module")
def twin_eye_in_hand():
    rig, data = noisy_rig("eye_in_hand", 11, poses=12, missing=0.1)
    return rig, calibrate_points("twin", data, rig.camera, bootstrap_samples=10)


def test_the_general_pipeline_recommends_the_ml_fit_on_the_twin_and_validates_every_method(twin_eye_in_hand):
    rig, result = twin_eye_in_hand
    assert result.method == "maximum_likelihood" and result.choice["paired_t"] <= 2
    assert {REPROJECTION, "maximum_likelihood", *cf.HAND_EYE, *cf.ROBOT_WORLD} >= set(result.held_out) >= {REPROJECTION}
    assert result.recommended.sensor.name == "camera_in_effector" and result.recommended.mount.name == "target_in_base"
    assert errors(result.recommended, rig)[0] < 1.5


def test_the_general_calibration_json_names_sensor_and_mount_by_setup(twin_eye_in_hand, tmp_path):
    _, result = twin_eye_in_hand
    files = [tmp_path / n for n in ("calibration.json", "camera_in_effector.ros.yaml", "camera_in_effector.txt")]
    write_point_outputs(result, *files)
    doc = json.loads(files[0].read_text())
    assert doc["setup"] == "eye_in_hand" and doc["method"] in doc["methods"] and doc["target_mount_estimated"]
    assert {"camera_in_effector", "target_in_base", "uncertainty", "validation", "poses_rejected", "frames"} <= set(doc)
    assert set(doc["validation"]) >= {"loo_px_median", "loo_px_p95", "loo_mm_median", "loo_mm_p95", "poses"}
    for entry in doc["methods"].values():
        Transform.from_matrix(entry["camera_in_effector"], "camera", "effector")
        assert "target_in_base" in entry and entry["validation"]["poses"] == 12
    assert len(doc["uncertainty"]["target_in_base"]["translation_mm"]) == 3
    assert "p_effector = camera_in_effector @ p_camera" in doc["frames"] and "p_base = target_in_base" in doc["frames"]
    ros = yaml.safe_load(files[1].read_text())
    assert (ros["header"]["frame_id"], ros["child_frame_id"]) == ("effector", "camera")
    np.testing.assert_allclose(np.loadtxt(files[2]), doc["camera_in_effector"], atol=1e-9)


def test_a_known_mount_is_used_as_given_and_unseen_poses_are_named():
    rig, data = noisy_rig("eye_to_hand", 12, poses=10)
    result = calibrate_points("known", data.subset(np.arange(1, 10)), rig.camera, rig.mount, True, bootstrap_samples=0)
    assert not result.estimate_mount and result.covariance.shape == (6, 6)
    assert all(np.allclose(e.mount.matrix, rig.mount.matrix) for e in result.estimates.values())
    assert errors(result.recommended, rig)[0] < 1.5
    assert unseen_poses(dict(enumerate(data.effector_in_base)), result.data) == [
        {"pose": 0, "reason": "no target point detected in any frame"}
    ]


def test_a_solver_that_returns_nan_counts_as_failed_not_a_crash():
    """OpenCV's hand-eye solvers return NaN on readings that contradict the images (issue 15's
    w-first quaternions, seed 4): that method is left out, the others go on."""
    assert cf._solved(lambda: (cf._rigid(np.full((3, 3), np.nan), np.zeros(3)), np.eye(4))) is None


def test_the_pairwise_closed_forms_are_validated_up_to_their_size():
    assert unvalidated(HAND_EYE_LOO_POSES) == {}
    skipped = unvalidated(HAND_EYE_LOO_POSES + 1)
    assert set(skipped) == set(cf.HAND_EYE) and all(str(HAND_EYE_LOO_POSES) in why for why in skipped.values())


def test_the_leave_one_pose_out_errors_do_not_depend_on_the_cores():
    rng = np.random.default_rng(8)
    rig = random_rig("eye_to_hand", rng, poses=10, target_points_m=board_points(4, 5, 0.02))
    data = synthetic_point_data(rig, ARM, rng, frames=3)
    start = cf.closed_forms(data, rig.camera, names=["hand_eye_park"])["hand_eye_park"]
    plain = refine(data, rig.camera, start.sensor, start.mount, True)
    ml, noise = estimate_noise(data, rig.camera, plain, 0.1)
    with cores(2):
        ml_forked, noise_forked = estimate_noise(data, rig.camera, plain, 0.1)
        forked = leave_one_out(data, rig.camera, noise_fixed_refit(data, rig.camera, ml, noise))
    assert noise_forked == noise and np.array_equal(ml_forked.sensor.matrix, ml.sensor.matrix)
    pd.testing.assert_frame_equal(
        forked, leave_one_out(data, rig.camera, noise_fixed_refit(data, rig.camera, ml, noise))
    )


def test_every_estimators_folds_at_once_are_each_ones_and_one_that_fails_has_none():
    rng = np.random.default_rng(9)
    rig = random_rig("eye_in_hand", rng, poses=8, target_points_m=board_points(4, 5, 0.02))
    data = synthetic_point_data(rig, ARM, rng)
    plain = Linearised.at(refine(data, rig.camera, rig.sensor, rig.mount, True), data, rig.camera).refit

    def fails_without_pose_3(subset):
        if 3 not in subset.poses:
            raise ValueError("needs pose 3")
        return plain(subset)

    with cores(2):
        found = leave_one_out_each(data, rig.camera, {"plain": plain, "fails": fails_without_pose_3})
    assert list(found) == ["plain"]
    pd.testing.assert_frame_equal(found["plain"], leave_one_out(data, rig.camera, plain))
