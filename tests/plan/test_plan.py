"""Next-best-pose planning (issue 8): candidate poses, predicted information, greedy choice, stopping rule."""

from dataclasses import replace

import cv2
import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from spotcal.calibrate import uncertainty
from spotcal.calibrate.ideal import measured_detection_noise
from spotcal.calibrate.observations import DOT_PX
from spotcal.calibrate.weighting import NoiseModel
from spotcal.core.camera import Camera, project_px
from spotcal.core.lab import IMAGE_MARGIN_PX, LAB_CAMERA_IN_BASE, MAX_FACING_DEG
from spotcal.core.plate import DOT_RADIUS_M, plate_outline_in_plate_m
from spotcal.core.transforms import Transform
from spotcal.plan import candidates as C
from spotcal.plan import information as I
from spotcal.plan import planner as P
from spotcal.plan import study as S
from spotcal.session.model import Detection, Plate
from spotcal.sim import arm, scene

NOISE = NoiseModel(0.1, 0.02, 2e-4, np.radians(0.02))
FRAMES = 10


@pytest.fixture(scope="module")
def cell():
    return C.Cell(arm.lab_robot(), Camera(), Plate(), Detection(), LAB_CAMERA_IN_BASE)


@pytest.fixture(scope="module")
def pool(cell):
    return C.sample_candidates(cell, 14, np.random.default_rng(8))


def information(cell, candidates):
    return uncertainty.pose_information(
        C.effector_matrices(candidates),
        FRAMES,
        cell.camera_in_base,
        cell.plate.in_effector,
        cell.camera,
        cell.plate.dots_in_plate_m,
        NOISE,
    )


def test_candidates_are_reachable_visible_facing_and_pass_the_size_filter(cell, pool):
    assert len(pool) == 14
    outline = np.vstack([plate_outline_in_plate_m(), cell.plate.dots_in_plate_m])
    for c in pool:
        assert cell.robot.within_limits(c.q_rad)
        assert np.allclose(cell.robot.effector_in_base(c.q_rad).matrix, c.effector_in_base.matrix)
        plate_in_camera = cell.camera_in_base.inverse() @ c.effector_in_base @ cell.plate.in_effector
        px = project_px(cell.camera, plate_in_camera.apply(outline))
        assert px.min() >= IMAGE_MARGIN_PX and np.all(px.max(axis=0) <= [767 - IMAGE_MARGIN_PX, 575 - IMAGE_MARGIN_PX])
        assert scene.facing_angle_deg(plate_in_camera) <= MAX_FACING_DEG
        areas = C.dot_areas_px(plate_in_camera.matrix[None], cell.plate, DOT_RADIUS_M, cell.camera)[0]
        assert np.all((areas > cell.detection.min_size) & (areas < cell.detection.max_size))
        assert C.problem(cell, c.q_rad) is None
    depths = [c.depth_m for c in pool]
    assert max(depths) - min(depths) > 0.3  # the whole usable depth range is offered, not just the lab's


def _moved(pose, rotation_about_plate=np.eye(3), shift_m=np.zeros(3), plate=Plate()):
    """``pose`` (effector_in_base) turned about the plate centre and shifted, in base axes."""
    centre = (pose @ plate.in_effector).translation_m
    delta = Transform.from_rotation_translation(
        rotation_about_plate, centre + shift_m - rotation_about_plate @ centre, "base", "base"
    )
    return delta @ pose


def test_no_tries_give_no_candidates_and_one_try_at_most_one(cell):
    assert C.sample_candidates(cell, 0, np.random.default_rng(0)) == []
    assert len(C.sample_candidates(cell, 3, np.random.default_rng(0), max_tries=1)) <= 1


def test_problem_names_each_violated_condition(cell, pool):
    c = pool[0]
    assert C.problem(cell, cell.robot.upper_limits + 0.1) == "outside the joint limits"
    tilted = Rotation.from_rotvec([np.radians(40), 0, 0]).as_matrix()
    assert "turned more than 25" in C.view_problem(cell, _moved(c.effector_in_base, tilted))
    assert "inside the image" in C.view_problem(cell, _moved(c.effector_in_base, shift_m=[0, 0.6, 0]))
    plate_z = (c.effector_in_base @ cell.plate.in_effector).translation_m[2]
    assert "table" in C.view_problem(cell, _moved(c.effector_in_base, shift_m=[0, 0, -0.05 - plate_z]))
    huge_min = replace(cell, detection=replace(cell.detection, min_size=5000, max_size=6000))
    assert "size filter" in C.problem(huge_min, c.q_rad)


def test_predicted_dot_area_matches_the_projected_disc(cell, pool):
    """The size test's disc model against the polygon of the dot's rim through the full lens model."""
    rim = (
        np.column_stack(
            [
                np.cos(np.linspace(0, 2 * np.pi, 200, endpoint=False)),
                np.sin(np.linspace(0, 2 * np.pi, 200, endpoint=False)),
                np.zeros(200),
            ]
        )
        * DOT_RADIUS_M
    )
    for c in pool[:4]:
        plate_in_camera = cell.camera_in_base.inverse() @ c.effector_in_base @ cell.plate.in_effector
        predicted = C.dot_areas_px(plate_in_camera.matrix[None], cell.plate, DOT_RADIUS_M, cell.camera)[0]
        for dot, area in zip(cell.plate.dots_in_plate_m, predicted):
            px = project_px(cell.camera, plate_in_camera.apply(rim + dot)).astype(np.float32)
            assert area == pytest.approx(cv2.contourArea(px), rel=0.08)


def test_planner_pick_lowers_the_predicted_covariance_more_than_random_ones(cell, pool):
    info = information(cell, pool)
    start = I.prior_information(6) + info[:6].sum(axis=0)  # six poses already taken
    offer = info[6:]
    pick = P.greedy(start, offer, 1)[0]
    scores = P.criterion(start + offer, "a", P.Target())
    rng = np.random.default_rng(3)
    others = rng.choice([i for i in range(len(offer)) if i != pick], 4, replace=False)
    assert np.all(scores[pick] < scores[others])
    four = P.greedy(I.prior_information(6), info, 4, "d")
    random_sets = [rng.choice(len(pool), 4, replace=False) for _ in range(20)]
    d = [P.criterion(I.prior_information(6) + info[s].sum(axis=0), "d", P.Target()) for s in (four, *random_sets)]
    assert d[0] < np.median(d[1:])
    assert len(set(P.greedy(start, offer, len(offer)))) == len(offer)  # distinct poses, all of them at most


def test_sigma_curve_shrinks_and_the_stopping_rule_triggers_at_the_target(cell, pool):
    info = information(cell, pool)
    curve = P.sigma_curve(I.prior_information(6), info)
    values = curve[P.SIGMA_COLUMNS].to_numpy()
    assert np.all(np.diff(values, axis=0) <= 1e-12)  # information only adds
    k = 7
    row = curve.iloc[k - 1]
    target = P.Target(row[["tx_mm", "ty_mm", "tz_mm"]].max(), row[["rx_deg", "ry_deg", "rz_deg"]].max())
    assert P.first_enough(curve, target) == k
    assert P.first_enough(curve, replace(target, translation_mm=target.translation_mm * 0.999)) != k
    assert P.first_enough(curve, P.Target(1e-6, 1e-6)) is None
    assert P.first_enough(curve, P.Target(1e3, 1e3), minimum=6) == 6


def test_detection_noise_levels_are_recovered_from_detected_and_true_dots():
    rng = np.random.default_rng(4)
    poses, frames = 40, 10
    truth = pd.DataFrame(rng.uniform(0, 500, (poses * frames, 8)), columns=DOT_PX)
    truth.insert(0, "frame", np.arange(poses * frames))
    bias = np.repeat(rng.normal(0, 0.05, (poses, 8)), frames, axis=0)
    detected = truth.copy()
    detected[DOT_PX] = truth[DOT_PX].to_numpy() + bias + rng.normal(0, 0.2, (poses * frames, 8))
    detected["pose"] = np.repeat(np.arange(poses), frames)
    detected["status"] = "ok"
    pixel, floor = measured_detection_noise(detected, truth)
    assert pixel == pytest.approx(0.2, rel=0.05)
    assert floor == pytest.approx(0.05, rel=0.3)


def test_study_seed_gives_true_errors_for_every_strategy(cell, pool):
    study = S.Study(noise=NOISE, seeds=1, poses=7, pool=12, evaluate=(6, 7))
    result = S.run_seed(pool, cell, study, seed=0)
    assert sorted(result["strategy"].unique()) == sorted(S.STRATEGIES)
    assert set(result["poses"]) == {6, 7}
    assert np.all(result["translation_error_mm"] < 5) and np.all(result["rotation_error_deg"] < 0.5)
    summary = S.summarise(result)
    assert set(S.headline(summary, 6, 7)) == {"translation_error_mm", "rotation_error_deg"}


def test_seed_spread_brackets_the_ratio_and_counts_the_seeds_the_planner_wins():
    rng = np.random.default_rng(4)
    rows = []
    for seed in range(30):
        random = rng.uniform(0.2, 0.4)
        for strategy, poses, error in (("random", 17, random), ("planner", 8, random * (0.5 if seed < 24 else 1.5))):
            rows.append(
                {
                    "seed": seed,
                    "strategy": strategy,
                    "poses": poses,
                    "translation_error_mm": error,
                    "rotation_error_deg": error / 10,
                }
            )
    spread = S.seed_spread(pd.DataFrame(rows), draws=500)
    for column in ("translation_error_mm", "rotation_error_deg"):
        low, high = spread[column]["ratio_95"]
        assert 0.3 < low < high < 1.0
        assert spread[column]["seeds_planner_better"] == pytest.approx(0.8)
