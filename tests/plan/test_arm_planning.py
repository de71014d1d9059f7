"""The planner with the calibration's arm error model (issue 27, item 1), on synthetic rigs of both
setups whose readings err by a known affine position error: its information of the arm's
parameters is what refits show, its poses determine them, and so predict the other poses."""

from dataclasses import replace

import numpy as np
import pytest

from spotcal.calibrate.arm import ArmCorrection
from spotcal.calibrate.refine import local_error, refine
from spotcal.calibrate.synthetic import affine_error_readings, random_rig, synthetic_point_data
from spotcal.calibrate.validation import prediction_errors
from spotcal.calibrate.weighting import NoiseModel
from spotcal.plan import general as G
from spotcal.plan.information import prior_information
from spotcal.plan.next_poses import planned_arm
from spotcal.plan.planner import Target, criterion, exchange, greedy

NOISE = NoiseModel(0.0, 0.1, 2e-4, np.radians(0.02))
B = np.array([[0.01, 0.003, 0.0], [0.0, -0.01, 0.0], [0.005, 0.0, 0.005]])  # 1 % over the arm's reach
SETUPS = ("eye_to_hand", "eye_in_hand")


def arm_session(setup, seed, noise=NOISE, poses=24):
    """A rig, its observations with the planted error B, and the affine model fitted to all of them."""
    rig = random_rig(setup, np.random.default_rng(seed), poses=poses)
    data = synthetic_point_data(rig, noise, np.random.default_rng(seed + 1))
    data = replace(data, effector_in_base=affine_error_readings(data.effector_in_base, B))
    zero = ArmCorrection.zero("affine", data.effector_in_base)
    full = refine(data, rig.camera, rig.sensor, rig.mount, True, jacobian=False, arm=zero)
    scene = G.scene_of(
        setup, rig.camera, full.sensor.matrix, full.mount.matrix, rig.target_points_m, "chessboard",
        data.effector_in_base, True,
    )  # fmt: skip
    return rig, data, full, scene


def held_out_px(rig, data, full, chosen) -> float:
    """Median px error of the poses not ``chosen``, predicted by the fit (arm model too) on those chosen."""
    fit = refine(data.subset(np.sort(chosen)), rig.camera, full.sensor, full.mount, True, jacobian=False, arm=full.arm)
    others = fit.arm.apply(data.subset(np.setdiff1d(np.arange(len(data)), chosen)))
    return float(prediction_errors(others, rig.camera, fit.sensor, fit.mount)["error_px"].median())


def test_the_arm_weights_are_the_squared_spread_of_the_positions_over_the_target():
    readings = np.tile(np.eye(4), (2, 1, 1))
    readings[:, :3, 3] = [[-0.1, 0.0, 0.0], [0.1, 0.0, 0.02]]
    affine = ArmCorrection.zero("affine", readings)
    weights = G.arm_weights(affine, readings, Target(translation_mm=2.0)).reshape(3, 3)
    # B_ij moves position i by B_ij (t_j − t̄_j): its column j weighs RMS(t_j − t̄_j)² / (2 mm)²
    np.testing.assert_allclose(weights, np.tile([0.1**2, 0.0, 0.01**2], (3, 1)) / 0.002**2)


@pytest.mark.parametrize("setup", SETUPS)
def test_the_exchange_leaves_no_single_swap_that_improves_the_set(setup):
    rig, data, full, scene = arm_session(setup, seed=0)
    offer = G.information(scene, data.effector_in_base, 1, NOISE, True, full.arm)
    prior, weights = prior_information(offer.shape[-1]), G.arm_weights(full.arm, data.effector_in_base)
    start = greedy(prior, offer, 6, "a", Target(), weights)
    swapped = exchange(prior, offer, start, "a", Target(), weights)

    def score(chosen):
        return float(criterion(prior + offer[list(chosen)].sum(axis=0), "a", Target(), weights))

    assert len(set(swapped)) == 6 and score(swapped) <= score(start)
    others = sorted(set(range(len(offer))) - set(swapped))
    best_swap = min(score([*swapped[:i], c, *swapped[i + 1 :]]) for i in range(6) for c in others)
    assert best_swap >= score(swapped) * (1 - 1e-9)


@pytest.mark.parametrize("setup", SETUPS)
def test_the_arm_blocks_predicted_sigma_is_the_spread_of_refits(setup):
    """The information with the arm block (`general.information`) against the empirical covariance
    of the fit itself on the planned poses: refits with fresh pixel noise (readings exact, so the
    pixel noise is the whole noise model and least squares is the ML fit)."""
    pixels_only = NoiseModel(0.0, 0.3, 0.0, 0.0)
    rig, data, full, scene = arm_session(setup, seed=0, noise=pixels_only)
    chosen = G.choose_recorded(scene, data.effector_in_base, 8, 1, pixels_only, True, "a", full.arm)
    offer = G.information(scene, data.effector_in_base[chosen], 1, pixels_only, True, full.arm)
    predicted = np.sqrt(np.diag(np.linalg.inv(offer.sum(axis=0))))
    true_arm = ArmCorrection.zero("affine", data.effector_in_base).moved(B.ravel())
    errors = []
    for seed in range(40):
        again = synthetic_point_data(rig, pixels_only, np.random.default_rng(100 + seed)).subset(np.sort(chosen))
        again = replace(again, effector_in_base=data.effector_in_base[np.sort(chosen)])
        fit = refine(again, rig.camera, rig.sensor, rig.mount, True, jacobian=False, arm=true_arm)
        errors.append(np.r_[local_error(fit.sensor, rig.sensor), fit.arm.values - true_arm.values])
    spread = np.std(errors, axis=0, ddof=1)
    ratio = spread / np.r_[predicted[:6], predicted[12:]]
    assert ((ratio > 0.7) & (ratio < 1.4)).all(), ratio.round(2)


@pytest.mark.parametrize("setup", SETUPS)
def test_the_planned_poses_with_the_arm_model_predict_the_others_better_than_random_ones(setup):
    """On each of three rigs the planner's 6 poses predict the other 18 at least as well as the median
    of 15 random 6-subsets (the greedy choice alone, blind to the arm's parameters, lost on most)."""
    for seed in range(3):
        rig, data, full, scene = arm_session(setup, seed)
        planned = G.choose_recorded(scene, data.effector_in_base, 6, 1, NOISE, True, "a", full.arm)
        rng = np.random.default_rng(0)
        random = [held_out_px(rig, data, full, rng.choice(len(data), 6, replace=False)) for _ in range(15)]
        assert held_out_px(rig, data, full, planned) <= np.median(random), seed


def test_spotcal_plan_takes_the_cartesian_arm_model_the_calibration_chose():
    affine = {"name": "affine", "parameters": {"B": B.tolist(), "centre_m": [0.1, 0.2, 0.3]}}
    arm, said = planned_arm({"arm_model": affine})
    np.testing.assert_allclose(arm.position_matrix, B)
    assert arm.name == "affine" and "affine" in said
    assert planned_arm({"arm_model": {"name": "plain", "parameters": {}}})[0] is None
    assert planned_arm({})[0] is None  # a calibration.json from before the arm models
    arm, said = planned_arm({"arm_model": {"name": "joint_offsets", "parameters": {"offsets_deg": [0.1]}}})
    assert arm is None and "not planned with" in said
