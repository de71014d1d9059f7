"""Calibration methods on synthetic pixels of a known geometry (thesis §4.1, §5)."""

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from spotcal.calibrate import methods, refine, robust, uncertainty
from spotcal.calibrate.ideal import ideal_bound, measured_noise, noisy_readings, synthetic_pose_data
from spotcal.calibrate.weighting import NoiseModel, estimate_noise
from spotcal.core.camera import Camera
from spotcal.core.pnp import solve_pnp
from spotcal.core.transforms import FrameMismatch, Transform
from spotcal.session.model import Plate

CAMERA = Camera()
PLATE = Plate()
DOTS = PLATE.dots_in_plate_m
NO_NOISE = NoiseModel(0.0)
LAB_NOISE = NoiseModel(0.3, 0.0, 1e-4, np.radians(0.005))  # pixel noise dominates


def lab_like(n_poses, rng):
    """A camera ≈1.19 m above the base looking down at ≈0.77 m in front (thesis Table 2), plate poses below it."""
    look_down = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1.0]])
    tilt = Rotation.from_rotvec(rng.normal(scale=0.03, size=3)).as_matrix()
    camera_in_base = Transform.from_rotation_translation(tilt @ look_down, [0.77, 0.0, 1.19], "camera", "base")
    effectors = []
    for _ in range(n_poses):
        centre = rng.uniform([0.68, -0.2, 0.0], [0.95, 0.2, 0.4])
        turn = Rotation.from_rotvec([0, 0, rng.uniform(-0.6, 0.6)]) * Rotation.from_rotvec(
            np.r_[rng.normal(scale=0.2, size=2), 0]
        )
        plate_in_base = Transform.from_rotation_translation(turn.as_matrix(), centre, "plate", "base")
        effectors.append((plate_in_base @ PLATE.in_effector.inverse()).matrix)
    return camera_in_base, np.stack(effectors)


def session_data(seed, noise=LAB_NOISE, n_poses=17, plate=PLATE.in_effector):
    rng = np.random.default_rng(seed)
    truth, effectors = lab_like(n_poses, rng)
    data = synthetic_pose_data(truth, effectors, plate, CAMERA, DOTS, np.full(n_poses, 10), noise, rng)
    return truth, effectors, data


def within(estimate, truth, mm, deg):
    dt, da = estimate.distance_to(truth)
    return dt * 1e3 < mm and da < deg


def test_pnp_result_is_read_as_base_in_camera_and_inverted_once():
    truth, _, data = session_data(0, NO_NOISE)
    points = methods.centres_in_base(data, PLATE.in_effector)
    import cv2

    _, rvec, tvec = cv2.solvePnP(points, data.centre_px, CAMERA.matrix, CAMERA.dist_coeffs, flags=cv2.SOLVEPNP_SQPNP)
    assert within(methods.solve_centres_pnp(points, data.centre_px, CAMERA), truth, 0.01, 1e-3)
    swapped = Transform.from_rvec_tvec(rvec, tvec, "camera", "base")  # the classic hand-eye misreading
    assert not within(swapped, truth, 100, 10)
    base_in_camera = solve_pnp(points, data.centre_px, CAMERA, "sqpnp", "base", refine=False)
    plate_in_base = data.effector(0) @ PLATE.in_effector
    assert (base_in_camera @ plate_in_base).name == "plate_in_camera"
    with pytest.raises(FrameMismatch):
        base_in_camera.inverse() @ plate_in_base.inverse()


@pytest.mark.parametrize("name", ["method1", "method2", "method3"])
def test_every_method_recovers_a_noise_free_geometry(name):
    truth, _, data = session_data(1, NO_NOISE)
    estimate = {
        "method1": lambda: methods.method1_pose_based(data, CAMERA, DOTS, PLATE.in_effector, False),
        "method2": lambda: methods.method2_point_pairs(data, PLATE.in_effector),
        "method3": lambda: methods.method3_centres_pnp(data, CAMERA, PLATE.in_effector),
    }[name]()
    assert within(estimate.sensor, truth, 0.01, 1e-3)


def test_robot_world_hand_eye_finds_camera_and_plate_in_effector():
    true_plate = Transform.from_matrix(
        refine.perturbed(PLATE.in_effector.matrix, np.r_[0.05, -0.03, 0.02, 0.004, 0.003, -0.005]), "plate", "effector"
    )
    truth, _, data = session_data(2, NO_NOISE, plate=true_plate)
    estimate = methods.method1_pose_based(data, CAMERA, DOTS, PLATE.in_effector, estimate_plate=True)
    assert within(estimate.sensor, truth, 0.01, 1e-3)
    assert within(estimate.mount, true_plate, 0.01, 1e-3)


def test_incremental_starts_at_the_fourth_pose_and_converges():
    truth, _, data = session_data(3)
    steps = methods.incremental(data, CAMERA, PLATE.in_effector)
    assert [len(s.poses_used) for s in steps] == list(range(4, 18))  # §4.2: from the 4th stored pose on
    assert within(steps[-1].sensor, truth, 2.0, 0.2)


def test_refinement_of_all_dots_beats_centres_only():
    errors = []
    for seed in range(4, 10):
        truth, _, data = session_data(seed)
        centres = methods.method3_centres_pnp(data, CAMERA, PLATE.in_effector)
        fit = refine.refine(data.points(DOTS), CAMERA, centres.sensor, PLATE.in_effector)
        errors.append([centres.sensor.distance_to(truth)[0], fit.sensor.distance_to(truth)[0]])
    centres_mm, refined_mm = np.mean(errors, axis=0) * 1e3
    assert refined_mm < centres_mm
    assert refined_mm < 1.0


def test_joint_estimation_of_plate_in_effector_removes_its_bias():
    true_plate = Transform.from_matrix(
        refine.perturbed(PLATE.in_effector.matrix, np.r_[0.03, 0, 0.02, 0.004, -0.003, 0.005]), "plate", "effector"
    )
    truth, _, data = session_data(11, plate=true_plate)
    start = methods.method3_centres_pnp(data, CAMERA, PLATE.in_effector).sensor
    fixed = refine.refine(data.points(DOTS), CAMERA, start, PLATE.in_effector, estimate_mount=False)
    joint = refine.refine(data.points(DOTS), CAMERA, start, PLATE.in_effector, estimate_mount=True)
    assert not within(fixed.sensor, truth, 2.0, 0.2)
    assert within(joint.sensor, truth, 1.5, 0.1)
    assert within(joint.mount, true_plate, 1.0, 0.3)


ROBOT_NOISE = NoiseModel(0.05, 0.0, 2e-4, np.radians(0.02))  # the simulator's lab regime: the robot dominates


@pytest.mark.parametrize("noise", [LAB_NOISE, ROBOT_NOISE], ids=["pixel-dominated", "robot-dominated"])
def test_one_wrong_robot_reading_is_rejected_by_pose_and_reason(noise):
    truth, _, data = session_data(12, noise)
    readings = data.effector_in_base.copy()
    readings[6] = refine.perturbed(readings[6], np.r_[0, 0, 0.05, 0.03, 0, 0])  # 3 cm and 3° off
    corrupted = replace(data, effector_in_base=readings)
    start = methods.method3_centres_pnp(corrupted, CAMERA, PLATE.in_effector).sensor
    assert not within(start, truth, 2.0, 0.2)
    kept, rejected, fit, _ = robust.reject_bad_poses(
        corrupted.points(DOTS), CAMERA, start, PLATE.in_effector, False, noise.pixel_px
    )
    assert [r["pose"] for r in rejected] == [6]
    assert "reprojection" in rejected[0]["reason"]
    assert 6 not in kept and len(kept) == 16
    assert within(fit.sensor, truth, 1.0, 0.1)


@pytest.mark.parametrize("noise", [LAB_NOISE, ROBOT_NOISE], ids=["pixel-dominated", "robot-dominated"])
def test_a_clean_session_loses_no_pose(noise):
    _, _, data = session_data(13, noise)
    start = methods.method3_centres_pnp(data, CAMERA, PLATE.in_effector).sensor
    kept, rejected, _, _ = robust.reject_bad_poses(
        data.points(DOTS), CAMERA, start, PLATE.in_effector, False, noise.pixel_px
    )
    assert rejected == [] and len(kept) == len(data)


def predicted_sigma(effectors, camera_in_base, noise, frames=10):
    """The Cramér–Rao 1σ the pose planner relies on (summed per-pose information, inverted)."""
    info = uncertainty.pose_information(effectors, frames, camera_in_base, PLATE.in_effector, CAMERA, DOTS, noise)
    return uncertainty.sigma_components(uncertainty.camera_covariance(info.sum(axis=0)))


@pytest.mark.parametrize(
    "seed, noise, trials, rtol",
    [(14, NoiseModel(0.5), 150, 0.3), (17, ROBOT_NOISE, 100, 0.35)],
    ids=["pixel-noise", "robot-dominated"],
)
def test_predicted_covariance_matches_the_ml_spread(seed, noise, trials, rtol):
    """What the pose planner relies on: the Cramér–Rao σ against the ML fit's Monte-Carlo spread."""
    truth, effectors, _ = session_data(seed, NO_NOISE)
    predicted = predicted_sigma(effectors, truth, noise)
    bound = ideal_bound(truth, effectors, PLATE.in_effector, CAMERA, DOTS, np.full(17, 10), noise, False, trials=trials)
    assert np.allclose(bound.translation_sigma_mm, predicted["translation_mm"], rtol=rtol)
    assert np.allclose(bound.rotation_sigma_deg, predicted["rotation_deg"], rtol=rtol)


def test_reported_sigma_tracks_the_true_error_with_robot_noise():
    """Robot noise correlates a pose's four dots; the per-pose sandwich must not be fooled (≈68 % within 1σ)."""
    inside = []
    for seed in range(30, 50):
        truth, _, data = session_data(seed, NoiseModel(0.3, 0.0, 3e-4, np.radians(0.03)))
        start = methods.method3_centres_pnp(data, CAMERA, PLATE.in_effector).sensor
        fit = refine.refine(data.points(DOTS), CAMERA, start, PLATE.in_effector)
        sigma = np.sqrt(np.diag(uncertainty.covariance(fit)))
        inside.append(np.abs(refine.local_error(fit.sensor, truth)) < sigma)
    assert 0.5 < np.mean(inside) < 0.85


def test_bootstrap_agrees_with_the_jacobian_sigma_in_scale():
    _, _, data = session_data(15)
    start = methods.method3_centres_pnp(data, CAMERA, PLATE.in_effector).sensor
    fit = refine.refine(data.points(DOTS), CAMERA, start, PLATE.in_effector)
    jac = uncertainty.sigma_components(uncertainty.covariance(fit))
    boot = uncertainty.bootstrap(data.points(DOTS), CAMERA, fit, samples=60)
    ratio = np.r_[boot["translation_mm"] / jac["translation_mm"], boot["rotation_deg"] / jac["rotation_deg"]]
    assert np.all((ratio > 0.4) & (ratio < 2.5))


def test_a_per_pose_detection_bias_costs_the_tilt_coupled_components_not_rz():
    """Why the simulated lab's recommended estimate sits ≈1.5× above its ideal bound
    (docs/calibration.md, "Estimator against its bound"): with the robot dominating, its reading
    error absorbs each pose's image shift, scale and spin; what still tells camera from arm is the
    plate's tilt seen in perspective, a signal of thousandths of a pixel. A per-pose detection
    bias of 0.006 px, which the bound leaves out, then widens rx, ry, tx, ty, hardly rz; the ML
    fit's Monte-Carlo spread and the Cramér–Rao σ agree on it."""
    sim_like = NoiseModel(0.0016, 0.0, 2e-4, np.radians(0.02))  # per-frame detection of the twin's renders
    biased = replace(sim_like, floor_px=0.006)
    truth, effectors, _ = session_data(17, NO_NOISE)
    frames = np.full(17, 10)
    spread = [
        ideal_bound(truth, effectors, PLATE.in_effector, CAMERA, DOTS, frames, n, False, trials=120, seed=5)
        for n in (sim_like, biased)
    ]
    widened = (
        np.r_[spread[1].rotation_sigma_deg, spread[1].translation_sigma_mm]
        / np.r_[spread[0].rotation_sigma_deg, spread[0].translation_sigma_mm]
    )
    cr = [predicted_sigma(effectors, truth, n) for n in (sim_like, biased)]
    predicted = (
        np.r_[cr[1]["rotation_deg"], cr[1]["translation_mm"]] / np.r_[cr[0]["rotation_deg"], cr[0]["translation_mm"]]
    )
    for ratios in (widened, predicted):
        assert np.all(ratios[[0, 1, 3, 4]] > 1.2) and ratios[2] < 1.15, ratios
    assert np.allclose(widened, predicted, rtol=0.2)


def test_the_noise_model_reads_the_robot_error_as_the_simulated_arm_makes_it():
    """The calibration's reading error (`weighting.reading_error`, reported = true @ error) is the
    twin's (`sim.arm.perturb`): the same rotation about the effector origin and shift along its axes."""
    from spotcal.calibrate.uncertainty import poses_only
    from spotcal.calibrate.weighting import reading_error, robot_jacobians
    from spotcal.sim import arm

    true = Transform.from_rotation_translation(
        Rotation.random(random_state=3).as_matrix(), [0.8, 0.1, 0.3], "effector", "base"
    )
    reported = arm.perturb(true, np.random.default_rng(9), 2e-3, 0.5)
    replay = np.random.default_rng(9)  # perturb draws the rotation vector, then the shift
    rotvec, shift = replay.normal(0, np.radians(0.5), 3), replay.normal(0, 2e-3, 3)
    assert np.allclose(reported.matrix, true.matrix @ reading_error(np.r_[rotvec, shift]), atol=1e-12)
    # and the model's users share it: a pure rotation error leaves the effector origin in place
    turned = noisy_readings(true.matrix[None], NoiseModel(0.0, 0.0, 0.0, 1e-2), np.random.default_rng(1))[0]
    assert np.allclose(turned[:3, 3], true.translation_m) and not np.allclose(turned, true.matrix)
    camera_in_base, _ = lab_like(1, np.random.default_rng(2))
    at_origin = poses_only(true.matrix[None], 1, np.zeros((1, 3)))
    origin_px = robot_jacobians(at_origin, CAMERA, camera_in_base, Transform.identity("target", "effector"))
    assert np.allclose(origin_px[..., :3], 0, atol=1e-6) and np.abs(origin_px[..., 3:]).max() > 100


def test_measured_noise_recovers_the_simulated_levels():
    rng = np.random.default_rng(16)
    true_px = rng.uniform(0, 500, size=(200, 8))
    pose_of_frame = np.repeat(np.arange(20), 10)
    bias = np.repeat(rng.normal(scale=2.0, size=(20, 8)), 10, axis=0)  # per-pose bias is not noise
    detected = true_px + bias + rng.normal(scale=0.4, size=true_px.shape)
    _, true_effectors = lab_like(400, rng)
    reported = noisy_readings(true_effectors, NoiseModel(0.0, 0.0, 5e-4, 1e-3), rng)
    noise = measured_noise(detected, true_px, pose_of_frame, reported, true_effectors)
    assert noise.pixel_px == pytest.approx(0.4, rel=0.1)
    assert noise.robot_translation_m == pytest.approx(5e-4, rel=0.1)
    assert noise.robot_rotation_rad == pytest.approx(1e-3, rel=0.1)


def test_ml_weighting_wins_when_robot_noise_dominates_and_finds_its_level():
    """The sim-like regime: sharp dots (0.05 px), robot readings off by 0.2 mm and 0.02° about the effector."""
    robot = ROBOT_NOISE
    plain_mm, ml_mm, levels = [], [], []
    for seed in range(60, 64):
        truth, _, data = session_data(seed, robot)
        start = methods.method3_centres_pnp(data, CAMERA, PLATE.in_effector).sensor
        plain = refine.refine(data.points(DOTS), CAMERA, start, PLATE.in_effector)
        ml, noise = estimate_noise(data.points(DOTS), CAMERA, plain, 0.05)
        plain_mm.append(plain.sensor.distance_to(truth)[0] * 1e3)
        ml_mm.append(ml.sensor.distance_to(truth)[0] * 1e3)
        levels.append(noise.robot_translation_m)
    assert np.mean(ml_mm) < 0.6 * np.mean(plain_mm)
    assert 1e-4 < np.median(levels) < 4e-4


@pytest.mark.parametrize("seed", [31, 44])
def test_the_noise_levels_are_not_left_at_the_floor_only_optimum(seed):
    """The twin's lab scenarios 31 and 44 (exact dot pixels, the controller's reported readings):
    started from the floor's explanation alone, the profile likelihood settled with the robot's
    rotation level at its lower bound and a 0.01 px floor (docs/calibration.md, "Estimator
    against its bound"); the rotation actually is ≈0.02° and there is no floor."""
    from spotcal.sim import arm
    from spotcal.sim.options import Options
    from spotcal.sim.scenarios import lab

    scenario = lab(CAMERA, seed, Options())
    true_effectors = np.stack([p.effector_in_base.matrix for p in scenario.poses])
    robot = arm.lab_robot()
    reported = np.stack([robot.effector_in_base(p.q_reported_rad).matrix for p in scenario.poses])
    exact = synthetic_pose_data(
        scenario.camera_in_base,
        true_effectors,
        scenario.plate_in_effector,
        CAMERA,
        DOTS,
        np.full(len(reported), 10),
        NO_NOISE,
        np.random.default_rng(0),
    )
    data = replace(exact, effector_in_base=reported)
    start = methods.method3_centres_pnp(data, CAMERA, scenario.plate_in_effector).sensor
    plain = refine.refine(data.points(DOTS), CAMERA, start, scenario.plate_in_effector)
    _, noise = estimate_noise(data.points(DOTS), CAMERA, plain, 0.0016)
    errors = np.linalg.inv(true_effectors) @ reported
    true_rotation_rad = np.sqrt(np.mean(Rotation.from_matrix(errors[:, :3, :3]).as_rotvec() ** 2))
    assert noise.robot_rotation_rad == pytest.approx(true_rotation_rad, rel=0.4)
    assert noise.floor_px < 0.002


def test_dot_image_centroid_is_the_polygon_centroid_of_its_projected_outline():
    """Quadrature of the oblique, distorted disc against cv2.moments of its outline (4000 points)."""
    import cv2

    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_euler("xy", [35, 20], degrees=True).as_matrix()
    pose[:3, 3] = [0.12, -0.08, 0.4]
    radius = 0.0075
    offsets, areas = refine.dot_images(pose[None], CAMERA, DOTS, radius)
    angle = np.linspace(0, 2 * np.pi, 4000, endpoint=False)
    for k, dot in enumerate(DOTS):
        outline = np.stack([dot[0] + radius * np.cos(angle), dot[1] + radius * np.sin(angle), 0 * angle], axis=1)
        px, _ = cv2.projectPoints(
            np.vstack([outline, dot]) @ pose[:3, :3].T + pose[:3, 3],
            np.zeros(3),
            np.zeros(3),
            CAMERA.matrix,
            CAMERA.dist_coeffs,
        )
        px = px.reshape(-1, 2)
        m = cv2.moments(px[:-1].astype(np.float32))
        assert areas[0, k] == pytest.approx(m["m00"], rel=1e-5)
        np.testing.assert_allclose(offsets[0, k], np.array([m["m10"], m["m01"]]) / m["m00"] - px[-1], atol=1e-4)
    assert np.abs(offsets).max() > 0.1  # an oblique near dot: far beyond detection noise


def test_centred_on_dots_recovers_the_radius_and_the_centre_images():
    truth, _, data = session_data(3, NO_NOISE)
    pose = refine.plates_in_camera(data, truth, PLATE.in_effector)
    offsets, areas = refine.dot_images(pose, CAMERA, DOTS, 0.0075)
    seen = replace(data, dots_px=data.dots_px + offsets)  # what a centroid detector measures
    centred, radius_m = refine.centred_on_dots(seen, CAMERA, DOTS, truth, PLATE.in_effector, areas)
    assert radius_m == pytest.approx(0.0075, rel=1e-3)
    assert np.abs(offsets).max() > 0.005
    np.testing.assert_allclose(centred.dots_px, data.dots_px, atol=1e-4)


@pytest.mark.parametrize("noise", [LAB_NOISE, ROBOT_NOISE], ids=["pixel-dominated", "robot-dominated"])
def test_the_profile_likelihood_steps_once_where_the_iterated_fit_agrees(noise):
    """`weighting.profile_deviance` profiles the calibration out with one Gauss–Newton step from the
    plain fit; at levels across the bounds it equals the deviance of the iterated weighted fit."""
    from spotcal.calibrate.weighting import pose_whitening, profile_deviance, robot_jacobians

    truth, _, data = session_data(21, noise)
    points = data.points(DOTS)
    start = methods.method3_centres_pnp(data, CAMERA, PLATE.in_effector).sensor
    plain = refine.refine(points, CAMERA, start, PLATE.in_effector)
    deviance, model, robot = profile_deviance(points, CAMERA, plain, noise.pixel_px)
    assert np.allclose(robot, robot_jacobians(points, CAMERA, plain.sensor, PLATE.in_effector))
    mask, kinds = refine.rows(points, depth=False)
    for levels in ([1e-3, 2e-4, 3e-4], [0.3, 1e-6, 1e-6], [1e-4, 2e-3, 1e-5]):
        weights = pose_whitening(robot, data.frames, model(np.log(levels)), mask, kinds)
        iterated = refine.refine(points, CAMERA, plain.sensor, PLATE.in_effector, weights=weights, jacobian=False)
        exact = np.sum(iterated.weighted_residuals**2) + np.sum(weights.logdet)
        assert deviance(np.log(levels)) == pytest.approx(exact, abs=2e-3)  # without the step: 7-230 off


def frames_with_bias(bias_px, poses=17, frames=10, seed=3):
    """frames.csv-like ok rows, the calibration's per-pose centroid-to-centre move and truth_dots.csv:
    detected = truth + move + a per-pose bias of ``bias_px`` + frame noise of 0.0016 px whose
    per-pose mean is exactly zero (so no bias comes from chance)."""
    from spotcal.calibrate.observations import DOT_PX

    rng = np.random.default_rng(seed)
    truth = pd.DataFrame(rng.uniform(0, 1000, (poses * frames, 8)), columns=DOT_PX)
    truth.insert(0, "frame", np.arange(poses * frames))
    noise = rng.normal(0, 0.0016, (poses, frames, 8))
    noise -= noise.mean(axis=1, keepdims=True)
    moves = pd.DataFrame(rng.normal(0, 0.006, (poses, 8)), columns=DOT_PX)
    per_pose = moves.to_numpy() + rng.normal(0, 1, (poses, 8)) * bias_px
    detected = truth.copy()
    detected[DOT_PX] = truth[DOT_PX].to_numpy() + np.repeat(per_pose, frames, axis=0) + noise.reshape(-1, 8)
    detected["pose"] = np.repeat(np.arange(poses), frames)
    return detected, moves, truth


SIM_LIKE = NoiseModel(0.0016, 0.0, 2e-4, np.radians(0.02))  # per-frame detection of the twin's renders


def test_without_a_detector_bias_the_second_bound_is_the_first():
    """The floor of `accuracy.detector_bias_px` is exactly 0 when the fitted dots' pose means are
    the truth (the move undone, frame noise not counted), and the same draws give the same bound."""
    from spotcal.calibrate.accuracy import detector_bias_px

    floor = detector_bias_px(*frames_with_bias(0.0))
    assert floor == 0.0
    truth, effectors, _ = session_data(17, NO_NOISE)
    first, second = (
        ideal_bound(truth, effectors, PLATE.in_effector, CAMERA, DOTS, np.full(17, 10), n, False, trials=15, seed=2)
        for n in (SIM_LIKE, replace(SIM_LIKE, floor_px=floor))
    )
    assert first.to_dict() == second.to_dict()


def test_a_known_per_pose_bias_is_measured_and_widens_the_bound():
    from spotcal.calibrate.accuracy import detector_bias_px

    floor = detector_bias_px(*frames_with_bias(0.006))
    assert floor == pytest.approx(0.006, rel=0.2)
    truth, effectors, _ = session_data(17, NO_NOISE)
    free, biased = (
        ideal_bound(truth, effectors, PLATE.in_effector, CAMERA, DOTS, np.full(17, 10), n, False, trials=40, seed=2)
        for n in (SIM_LIKE, replace(SIM_LIKE, floor_px=floor))
    )
    assert biased.translation_rms_mm > 1.1 * free.translation_rms_mm
    assert biased.rotation_rms_deg > 1.1 * free.rotation_rms_deg
