"""The answer box (spotcal.report.answerbox): numbers at the precision their 1σ supports, the
rotation σ labelled for what they are, the frame and its convention said."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fixtures.reports import CAMERA_IN_BASE, HOSTILE
from spotcal.report.answerbox import answer, answer_html, decimals, significant, with_sigma


@pytest.mark.parametrize(
    "sigma, places",
    [(0.07, 2), (0.15, 2), (0.4, 1), (0.96, 1), (0.096, 2), (3.0, 0), (23.0, -1), (1.2e-5, 6)],
)
def test_sigma_shows_one_significant_digit_two_when_it_is_a_one(sigma, places):
    assert decimals(sigma) == places


@pytest.mark.parametrize("sigma", [None, 0.0, -1.0, float("nan"), float("inf")])
def test_no_usable_sigma_gives_no_precision(sigma):
    assert decimals(sigma) is None


@pytest.mark.parametrize(
    "value, sigma, text",
    [
        (770.1234, 0.07, "770.12 ± 0.07"),  # the case: a 0.07 mm σ is not shown to 1 cm
        (0.1191, 0.12, "0.12 ± 0.12"),
        (-0.0004, 0.07, "0.00 ± 0.07"),  # no "-0.00"
        (1190.4, 23.0, "1190 ± 20"),
        (1.23456789, None, "1.234568"),
    ],
)
def test_with_sigma(value, sigma, text):
    assert with_sigma(value, sigma) == text


def _calibration(key="camera_in_base", pose=CAMERA_IN_BASE, **extra):
    return {
        key: pose.tolist(),
        "method": "m",
        "methods": {"m": {key: pose.tolist(), "poses_used": [0, 1]}},
        "uncertainty": {"translation_mm": [0.07, 0.14, 0.9], "rotation_deg": [0.008, 0.02, 0.005]},
        **extra,
    }


def test_the_numbers_read_back_to_the_pose_within_their_precision():
    shown = answer(_calibration())
    # one precision per row: that of its smallest 1σ
    assert shown["position_mm"] == ["770.00 ± 0.07", "0.00 ± 0.14", "1190.00 ± 0.90"]
    rotation = CAMERA_IN_BASE[:3, :3]
    quaternion = [float(q) for q in shown["quaternion_xyzw"]]
    # the smallest rotation σ, 0.005° = 8.7e-5 rad, moves a quaternion component by 4e-5: 5 decimals
    assert all(len(q.split(".")[1]) == 5 for q in shown["quaternion_xyzw"])
    assert np.allclose(Rotation.from_quat(quaternion).as_matrix(), rotation, atol=1e-4)
    rpy = [float(a) for a in shown["rpy_deg"]]  # roll about x, pitch about y, yaw about z, all fixed axes
    assert np.allclose(Rotation.from_euler("xyz", rpy, degrees=True).as_matrix(), rotation, atol=1e-4)
    assert shown["rotation_sigma_deg"] == ["0.008", "0.020", "0.005"]


def test_a_rough_answer_is_shown_roughly_and_one_without_sigma_in_full():
    rough = _calibration()
    rough["uncertainty"] = {"translation_mm": [3.0, 3.0, 3.0], "rotation_deg": [4.0, 3.0, 5.0]}
    shown = answer(rough)
    assert shown["position_mm"][0] == "770 ± 3" and shown["rpy_deg"][2] == "90"  # 3° σ: whole degrees
    del rough["uncertainty"]
    shown = answer(rough)
    assert shown["position_mm"][0] == "770.000000" and shown["rotation_sigma_deg"] == [None, None, None]


def test_a_rotation_sigma_of_zero_is_shown_not_a_crash():
    exact = _calibration(uncertainty={"translation_mm": [0.07, 0.14, 0.9], "rotation_deg": [0.1, 0.0, 0.2]})
    assert answer(exact)["rotation_sigma_deg"] == ["0.10", "0.000000", "0.20"]  # no precision from a 0 σ: in full


def test_the_box_labels_the_rotation_sigma_as_small_rotations_about_the_parent_axes():
    page = answer_html(_calibration())
    assert "Small rotations about the base frame's x, y, z axes" in page and "not the 1σ of roll, pitch or yaw" in page
    rpy_row = page[page.index("roll, pitch, yaw (deg)") :].split("</tr>")[0]
    assert "±" not in rpy_row and "σ" not in rpy_row
    assert "OpenCV optical frame" in page and "p_base = R · p_camera + t" in page
    assert "ZYZ" not in page and "phi" not in page


def test_an_eye_in_hand_answer_is_said_to_be_in_the_effector_frame():
    pose = np.array([[0, -1, 0, 0.065], [1, 0, 0, 0], [0, 0, 1, 0.035], [0, 0, 0, 1.0]])
    page = answer_html(_calibration("camera_in_effector", pose))
    assert "The answer: camera_in_effector" in page and "effector frame" in page and "p_effector = R" in page
    assert "base" not in page


def test_warnings_show_escaped_and_only_when_there_are_some():
    assert "spotcal-warnings" not in answer_html(_calibration(warnings=[]))
    page = answer_html(_calibration(warnings=["pose 3 moved", HOSTILE]))
    assert page.count("<li>") == 2 and "pose 3 moved" in page
    assert HOSTILE not in page and "&lt;script&gt;" in page


@pytest.mark.parametrize(
    "value, text",
    [
        (1.3456, "1.35"),
        (3.27, "3.3"),
        (0.2749, "0.27"),
        (0.1449, "0.145"),
        (0.586, "0.59"),
        (19.9, "19.9"),
        (None, "?"),
    ],
)
def test_a_measured_error_shows_two_significant_digits_three_when_the_first_is_a_one(value, text):
    assert significant(value) == text


def test_the_box_says_in_one_line_what_to_expect_and_what_the_sigma_means():
    validation = {"loo_px_median": 0.457, "loo_px_p95": 0.729, "loo_mm_median": 1.3456, "loo_mm_p95": 3.27, "poses": 17}
    page = answer_html(_calibration(validation=validation))
    lead = page[page.index('class="spotcal-expect"') :].split("</p>")[0]
    assert "predicts an unseen pose to 1.35 mm median, 3.3 mm in 95 % (0.46 px median, 0.73 px in 95 %)" in lead
    assert "each of 17 poses predicted from the others" in lead and 'href="#fig-validation_per_pose"' in lead
    assert "The 1σ (± 0.07–0.90 mm here) is how far the answer itself may be from the true pose" in page
    assert "spotcal-expect" not in answer_html(_calibration())  # no validation: no line of what to expect
