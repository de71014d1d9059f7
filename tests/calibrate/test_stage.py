"""The calibrate stage on simulated four-dot sessions after detection: the output contract (the
engine serves the plate as any target; the thesis's own methods are tests/thesis')."""

import json
import shutil

import numpy as np
import pandas as pd
import pytest
import yaml

from spotcal.calibrate.closed_forms import HAND_EYE, ROBOT_WORLD
from spotcal.calibrate.point_pipeline import RECOMMENDED, REPROJECTION
from spotcal.calibrate.stage import calibrate
from spotcal.core.transforms import Transform
from spotcal.detect.stage import detect
from spotcal.paths import rule_files
from spotcal.problems import EXIT_BAD_INPUT, read_problems
from spotcal.session.truth import load_truth
from spotcal.thesis.stage import thesis_analysis


def calibrate_again(session, results, truth=None, bootstrap=20):
    files = {**rule_files("calibrate", session, results), "figures": None}
    truth = [session / "truth.yaml"] if truth is None else truth
    calibrate(**files, truth=truth, bootstrap=bootstrap, trials=10)
    return json.loads((results / "calibration.json").read_text())


def calibrated(session, results, bootstrap=20):
    detect(**{**rule_files("detect", session, results), "figures": None})
    return calibrate_again(session, results, bootstrap=bootstrap)


@pytest.fixture(scope="module")
def small_lab(make_session, tmp_path_factory):
    session = make_session("lab", 5, poses=9, frames=3)
    results = tmp_path_factory.mktemp("results") / "lab"
    return session, results, calibrated(session, results)


def test_calibration_json_has_the_contract_fields(small_lab):
    session, results, doc = small_lab
    assert doc["session"] == "lab" and doc["method"] in doc["methods"]
    assert set(doc["methods"]) == {RECOMMENDED, REPROJECTION, *HAND_EYE, *ROBOT_WORLD}
    validation = doc["validation"]
    assert validation["poses"] == 9 and validation["points"] == 36 and len(validation["per_pose"]) == 9
    assert 0 < validation["loo_px_median"] <= validation["loo_px_p95"] < 5
    for result in doc["methods"].values():
        Transform.from_matrix(result["camera_in_base"], "camera", "base")
        assert result["rms_reprojection_px"] >= 0 and len(result["poses_used"]) >= 6
    assert len(doc["uncertainty"]["translation_mm"]) == 3 and len(doc["uncertainty"]["rotation_deg"]) == 3
    assert doc["poses_rejected"] == []
    truth = load_truth(session)
    dt, da = Transform.from_matrix(doc["camera_in_base"], "camera", "base").distance_to(truth.camera_in_base)
    assert dt < 0.005 and da < 0.5


def test_ros_and_text_outputs_agree(small_lab):
    _, results, doc = small_lab
    ros = yaml.safe_load((results / "camera_pose.ros.yaml").read_text())
    assert ros["header"]["frame_id"] == "base" and ros["child_frame_id"] == "camera"
    r, t = ros["transform"]["rotation"], ros["transform"]["translation"]
    from_ros = Transform.from_xyz_quat([t["x"], t["y"], t["z"]], [r["x"], r["y"], r["z"], r["w"]], "camera", "base")
    matrix = np.loadtxt(results / "camera_pose.txt")
    assert np.allclose(from_ros.matrix, doc["camera_in_base"], atol=1e-8)
    assert np.allclose(matrix, doc["camera_in_base"], atol=1e-8)


def test_rerun_is_byte_identical(small_lab, tmp_path):
    session, results, _ = small_lab
    again = tmp_path / "lab"
    again.mkdir()
    for name in ("frames.csv", "points.csv"):
        (again / name).write_bytes((results / name).read_bytes())
    calibrate_again(session, again)
    for name in ("calibration.json", "camera_pose.ros.yaml", "camera_pose.txt", "export/camera_pose.yaml"):
        assert (again / name).read_bytes() == (results / name).read_bytes(), name


def test_accuracy_has_both_bounds(small_lab):
    _, _, doc = small_lab
    accuracy = doc["accuracy"]
    assert accuracy["ideal"]["translation_rms_mm"] > 0 and accuracy["method"] == doc["method"]
    biased = accuracy["ideal_with_detector_bias"]
    assert accuracy["ideal"]["noise"]["floor_px"] == 0 and biased["noise"]["floor_px"] > 0
    assert biased["trials"] == accuracy["ideal"]["trials"] == 10
    error = accuracy["methods"][doc["method"]]["translation_error_mm"]
    assert accuracy["recommended_over_ideal_with_detector_bias"]["translation"] == pytest.approx(
        error / biased["translation_rms_mm"]
    )


def test_a_measured_camera_in_base_alone_gives_the_true_errors_without_the_bounds(small_lab, tmp_path):
    """Issue 15: truth.yaml with only camera_in_base (a laser tracker's), no truth_dots.csv."""
    session, results, _ = small_lab
    measured = tmp_path / "lab"
    shutil.copytree(session, measured, ignore=shutil.ignore_patterns("truth*"))
    true_pose = yaml.safe_load((session / "truth.yaml").read_text())["camera_in_base"]
    (measured / "truth.yaml").write_text(yaml.safe_dump({"camera_in_base": true_pose}))
    again = tmp_path / "results"
    again.mkdir()
    for name in ("frames.csv", "points.csv"):
        (again / name).write_bytes((results / name).read_bytes())
    accuracy = calibrate_again(measured, again, truth=[measured / "truth.yaml"])["accuracy"]
    assert set(accuracy) == {"session", "method", "methods", "recommended_error_in_sigma"}
    assert accuracy["methods"][accuracy["method"]]["translation_error_mm"] > 0


@pytest.mark.slow  # a calibration with its robust refits, seconds: CI runs it
def test_a_wrong_robot_reading_is_rejected_and_named(make_session, tmp_path):
    session = make_session("lab", 7, poses=10, frames=2, corrupt_pose=4)
    doc = calibrated(session, tmp_path / "lab")
    assert [r["pose"] for r in doc["poses_rejected"]] == [4]
    assert 4 not in doc["methods"][doc["method"]]["poses_used"]
    truth = load_truth(session)
    dt, da = Transform.from_matrix(doc["camera_in_base"], "camera", "base").distance_to(truth.camera_in_base)
    assert dt < 0.002 and da < 0.2


def test_bad_pixels_are_reported_with_file_and_row(small_lab, tmp_path):
    session, results, _ = small_lab
    points = pd.read_csv(results / "points.csv")
    points["u"] = points["u"].astype(object)
    points.loc[5, "u"] = "n/a"
    bad = tmp_path / "lab"
    bad.mkdir()
    (bad / "frames.csv").write_bytes((results / "frames.csv").read_bytes())
    points.to_csv(bad / "points.csv", index=False)
    with pytest.raises(SystemExit) as stop:
        calibrate_again(session, bad, bootstrap=5)
    assert stop.value.code == EXIT_BAD_INPUT
    [problem] = read_problems(bad / "problems.csv")
    assert problem.file.endswith("points.csv") and problem.row == 6 and "'u'" in problem.message


@pytest.mark.slow  # ten seconds of rendering and fitting: CI runs it
def test_plate_in_effector_is_estimated_when_the_session_says_it_is_not_known(make_session, tmp_path):
    session = make_session("lab", 8, poses=12, frames=2, plate_offset_m=0.005, plate_offset_deg=2.0)
    results = tmp_path / "lab"
    doc = calibrated(session, results)
    truth = load_truth(session)
    assert doc["target_mount_estimated"] is True
    refined = Transform.from_matrix(doc["camera_in_base"], "camera", "base").distance_to(truth.camera_in_base)
    thesis_analysis(**rule_files("thesis_calibration", session, results))
    method3 = json.loads((results / "thesis.json").read_text())["methods"]["method3_centres_pnp"]
    thesis = Transform.from_matrix(method3["camera_in_base"], "camera", "base")
    plate = Transform.from_matrix(doc["plate_in_effector"], "plate", "effector").distance_to(truth.plate_in_effector)
    assert refined[0] < 0.0015 and refined[1] < 0.1
    assert plate[0] < 0.0015 and plate[1] < 0.2
    assert thesis.distance_to(truth.camera_in_base)[0] > 2 * refined[0]  # the stated plate biases method 3
