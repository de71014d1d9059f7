"""The calibration of a real rig (issue 13's must-show): jin2023_eyetobase from ../shared/real made
into a session as benchmarks/real.py makes it, through the stages the workflow runs; and kuka2's
arm model shown and exported (issue 25); skipped, saying why, where that folder is absent."""

import numpy as np
import pandas as pd
import pytest
import yaml

from fixtures.real import jin2023_session, kuka2_session, real_dataset
from fixtures.stages import calibrate_session
from spotcal.calibrate.arm import ArmCorrection
from spotcal.calibrate.closed_forms import HAND_EYE, ROBOT_WORLD
from spotcal.calibrate.observations import first_effector_per_pose
from spotcal.export.correction import correct_reading
from spotcal.report.answerbox import answer_html
from spotcal.session.load import load_session

JIN = real_dataset("jin2023_eyetobase")


@pytest.mark.skipif(JIN is None, reason="../shared/real/jin2023_eyetobase is absent (real data, not in the repo)")
@pytest.mark.slow
def test_jin2023_predicts_held_out_poses_as_well_as_the_best_of_nine_estimators(tmp_path):
    """Issue 13: leave-one-pose-out ≤ 0.91 px median, ≤ 2.26 px p95, where OpenCV's closed forms
    reach 1.24–1.88 px; the bad-pose test takes out the one pose whose reading is off."""
    folder, results = jin2023_session(JIN, tmp_path / "raw" / "jin2023"), tmp_path / "results"
    found = calibrate_session(folder, results, bootstrap=10)
    frames = pd.read_csv(results / "frames.csv")
    loo = found["validation"]
    assert (frames["status"] == "ok").all() and loo["poses"] == 50
    assert loo["loo_px_median"] <= 0.91 and loo["loo_px_p95"] <= 2.26, loo
    closed = [found["methods"][name]["validation"]["loo_px_median"] for name in (*HAND_EYE, *ROBOT_WORLD)]
    assert 1.2 < min(closed) and max(closed) < 2.0
    assert [r["pose"] for r in found["poses_rejected"]] == [13]
    assert found["depth_scale"] == pytest.approx(1 / 1.0015, abs=3e-4)
    # issue 25: the plain arm model kept (the affine one predicts no better), and the 1σ grown to
    # cover it, since it predicts as well and turns the camera by 1.5° about the base's z; the ML
    # fit with its own arm model predicts no better either, so the pair without parameters is taken
    assert found["arm_model"]["name"] == "plain"
    choice = found["method_choice"]
    assert found["method"] == "reprojection_ls" and abs(choice["paired_t"]) <= 2.0, choice["why"]
    assert [c["estimator"] for c in found["uncertainty"]["inflation"]["covering"]] == ["affine"]
    assert max(found["uncertainty"]["translation_mm"]) < 6.0
    share = found["validation"]["coverage_68"]["share_reported"]
    assert 0.55 <= share <= 0.80 or any("1σ" in w for w in found["warnings"]), (share, found["warnings"])


KUKA2 = real_dataset("kuka2_eyeinhand")


@pytest.mark.skipif(KUKA2 is None, reason="../shared/real/kuka2_eyeinhand is absent (real data, not in the repo)")
@pytest.mark.slow
def test_kuka2_shows_the_arms_error_on_the_first_screen_and_exports_its_correction(tmp_path):
    """Issue 25's must-show: the answer box says the held-out p95 and the arm's error in one
    sentence; the export keeps the plain answer and the correction, which `correct_reading`
    applies to a reading as the calibration did."""
    folder, results = kuka2_session(KUKA2, tmp_path / "raw" / "kuka2"), tmp_path / "results"
    found = calibrate_session(folder, results, bootstrap=0)
    arm = found["arm_model"]
    assert arm["name"] == "affine" and arm["loo_with"]["loo_px_p95"] <= 1.70, arm["models"]
    # the ML fit's own richer model predicts as well, not better: the pair with fewer parameters
    choice = found["method_choice"]
    assert found["method"] == "reprojection_ls" and abs(choice["paired_t"]) <= 2.0, choice["why"]
    assert choice["arm_parameters"]["reprojection_ls"] < choice["arm_parameters"]["maximum_likelihood"]
    sentence = answer_html(found)
    assert f"off by up to {arm['largest_shift_mm']:.2g} mm" in sentence
    assert f"{arm['loo_with']['loo_px_p95']:.2f} px in 95 % (p95)" in sentence
    exported = yaml.safe_load((results / "export" / "arm_correction.yaml").read_text())
    plain = yaml.safe_load((results / "export" / "camera_pose.yaml").read_text())
    assert [plain["translation_m"][k] for k in "xyz"] == pytest.approx(
        np.asarray(arm["plain"]["camera_in_effector"])[:3, 3]
    )
    correction = ArmCorrection.from_parameters(arm["name"], arm["parameters"])
    reading = first_effector_per_pose(load_session(folder))[0]
    np.testing.assert_allclose(
        correct_reading(exported, reading), correction.effector_in_base(reading[None])[0], atol=1e-9
    )


@pytest.mark.skipif(JIN is None, reason="../shared/real/jin2023_eyetobase is absent (real data, not in the repo)")
@pytest.mark.slow
def test_jin2023_joint_offsets_through_its_nominal_urdf_do_not_predict_better_so_the_plain_model_is_kept(tmp_path):
    """Issue 25: the readings as joint.txt's angles through the Zu7's nominal URDF (SOURCE.md: the
    controller's readings are that model's kinematics to 0.14 mm); the offsets of q2-q5 are fitted
    (q1 is the camera's turn about the base axis, q6 the mount's about the flange: the mount is
    estimated) and predict the held-out poses no better, so plain is kept, and arm_model says so."""
    folder = jin2023_session(JIN, tmp_path / "raw" / "jin2023", joints=True)
    found = calibrate_session(folder, tmp_path / "results", bootstrap=0)
    arm = found["arm_model"]
    joints = arm["models"]["joint_offsets"]
    assert arm["name"] == "plain" and joints["paired_t"] <= 2.0, arm["why"]
    assert "joint_offsets t = " in arm["why"]
    assert joints["parameters"]["joints"] == ["q2", "q3", "q4", "q5"]
    assert set(joints["parameters"]["not_fitted"]) == {"q1", "q6"}
    assert len(joints["sigma"]["offsets_deg"]) == 4
    assert arm["loo_with"] == arm["loo_without"] and found["validation"]["loo_px_median"] <= 0.884
