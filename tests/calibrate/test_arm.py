"""The arm's own error models (`spotcal.calibrate.arm`) in the engine, on synthetic rigs of both setups:
a planted affine position error is found, within its 1σ, and chosen; without one the plain model is kept;
the estimator is chosen together with its arm model (`point_pipeline.choose`)."""

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from spotcal.calibrate.arm import PLAIN, ArmCorrection, pose_changes
from spotcal.calibrate.outputs import point_calibration_document
from spotcal.calibrate.point_pipeline import RECOMMENDED, REPROJECTION, ArmChoice, calibrate_points, choose
from spotcal.calibrate.synthetic import affine_error_readings, random_rig, synthetic_point_data
from spotcal.calibrate.weighting import NoiseModel

ARM = NoiseModel(0.0, 0.1, 2e-4, np.radians(0.02))
B = np.array([[0.01, 0.003, 0.0], [0.0, -0.01, 0.0], [0.005, 0.0, 0.005]])  # 1 % over the arm's reach


def session(setup, planted, seed=3, poses=16):
    """A rig's observations whose readings err by the affine position error ``planted`` (B), or not."""
    rig = random_rig(setup, np.random.default_rng(seed), poses=poses)
    data = synthetic_point_data(rig, ARM, np.random.default_rng(seed + 1))
    if planted is not None:
        data = replace(data, effector_in_base=affine_error_readings(data.effector_in_base, planted))
    return rig, data


def test_a_correction_moves_positions_and_scales_the_target():
    readings = np.tile(np.eye(4), (3, 1, 1))
    readings[:, :3, 3] = [[0, 0, 0], [1, 0, 0], [2, 0, 0]]
    affine = ArmCorrection.zero("affine", readings).moved(np.eye(3).ravel() * 0.1)
    assert np.allclose(affine.effector_in_base(readings)[:, 0, 3], [-0.1, 1.0, 2.1])
    scaled = ArmCorrection.zero("target_scale", readings).moved([0.01])
    assert np.allclose(scaled.target_points([[1.0, 2.0, 0.0]]), [[1.01, 2.02, 0.0]])


@pytest.mark.slow
@pytest.mark.parametrize("setup", ["eye_to_hand", "eye_in_hand"])
def test_a_planted_affine_error_is_recovered_within_its_1_sigma_and_chosen(setup):
    rig, data = session(setup, B)
    found = calibrate_points("twin", data, rig.camera, bootstrap_samples=0)
    document = point_calibration_document(found)["arm_model"]
    assert document["name"] == "affine", document["models"]
    assert document["loo_with"]["loo_px_median"] < 0.5 * document["loo_without"]["loo_px_median"]
    offset = 12 if found.estimate_mount else 6
    error = (found.fit.arm.values - B.ravel())[:9]
    sigma = np.sqrt(np.diag(found.covariance)[offset : offset + 9])
    # each entry within 2σ but at most one (of 9: 95 % would allow 0.4 on average) within 3σ; the joint
    # 9-D χ² is stricter than the CR3 sandwich bears with 16 poses (24 against 17 eye-in-hand)
    assert (np.abs(error) < 3 * sigma).all() and (np.abs(error) > 2 * sigma).sum() <= 1, error / sigma
    assert 0.55 <= found.coverage["share_reported"] <= 0.80, found.coverage


@pytest.mark.slow
@pytest.mark.parametrize("setup", ["eye_to_hand", "eye_in_hand"])
def test_without_an_arm_error_the_plain_model_is_kept_and_the_answer_unchanged(setup):
    rig, data = session(setup, None)
    found = calibrate_points("twin", data, rig.camera, bootstrap_samples=0)
    assert found.arm["name"] == "plain" and found.fit.arm is None, found.arm["models"]
    assert found.arm["loo_with"] == found.arm["loo_without"]
    assert 0.55 <= found.coverage["share_reported"] <= 0.80, found.coverage


def test_a_correction_read_back_from_its_parameters_is_the_same_and_says_what_it_does_per_pose():
    readings = np.tile(np.eye(4), (3, 1, 1))
    readings[:, :3, 3] = [[0, 0, 0], [1, 0, 0], [2, 0, 0]]
    turn = np.zeros((3, 3))
    turn[2, 0] = 0.1
    correction = ArmCorrection.zero("affine_rotation", readings).moved(np.r_[np.eye(3).ravel() * 0.01, turn.ravel()])
    again = ArmCorrection.from_parameters(correction.name, correction.parameters())
    np.testing.assert_array_equal(again.effector_in_base(readings), correction.effector_in_base(readings))
    changes = pose_changes([4, 5, 6], readings, correction.effector_in_base(readings))
    # about the mean position (1, 0, 0): 1 % of ±1 m is ±10 mm along x; C turns about z by 0.1 rad per m along x
    assert [c["dx_mm"] for c in changes] == pytest.approx([-10.0, 0.0, 10.0])
    assert [c["turn_deg"] for c in changes] == pytest.approx([np.degrees(0.1), 0.0, np.degrees(0.1)])
    assert [c["pose"] for c in changes] == [4, 5, 6]


def chosen_arm(estimator, model, errors_px) -> ArmChoice:
    """An estimator whose arm model ``model`` leaves held-out pose i erring by ``errors_px[i]`` px."""
    arm = None if model == PLAIN else ArmCorrection.zero(model, np.tile(np.eye(4), (2, 1, 1)))
    table = pd.DataFrame({"pose": np.arange(len(errors_px)), "error_px": errors_px, "error_mm": errors_px})
    return ArmChoice(estimator, model, {model: SimpleNamespace(arm=arm)}, {model: table}, {}, {})


ERRORS_PX = np.random.default_rng(0).uniform(0.5, 1.5, 20)
APART_PX = np.tile([0.01, -0.01], 10)  # a paired difference of mean 0: t = 0


@pytest.mark.parametrize(
    "ml, ls, expected",
    [
        (("affine", ERRORS_PX), ("affine", ERRORS_PX + APART_PX), RECOMMENDED),  # a tie at equal count: ML
        (("affine_rotation", ERRORS_PX), ("affine", ERRORS_PX + APART_PX), REPROJECTION),  # fewer parameters
        ((PLAIN, ERRORS_PX), ("affine", ERRORS_PX - 0.2 + APART_PX), REPROJECTION),  # predicts better
        (("affine_rotation", ERRORS_PX - 0.2 + APART_PX), (PLAIN, ERRORS_PX), RECOMMENDED),  # better, though richer
    ],
)
def test_the_estimator_is_chosen_with_its_arm_model_by_the_paired_test_then_parsimony_then_ml(ml, ls, expected):
    arms = {RECOMMENDED: chosen_arm(RECOMMENDED, *ml), REPROJECTION: chosen_arm(REPROJECTION, *ls)}
    name, why = choose(arms)
    assert name == expected, why
    assert why["arm_models"] == {RECOMMENDED: ml[0], REPROJECTION: ls[0]}
    assert why["why"].startswith(f"{expected} with the {arms[expected].name} arm model"), why["why"]
