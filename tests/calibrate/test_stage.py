"""The calibrate stage on simulated sessions through detection and localisation: the output contract."""

import json
import shutil

import numpy as np
import pandas as pd
import pytest
import yaml

from spotcal.calibrate.closed_forms import HAND_EYE, ROBOT_WORLD
from spotcal.calibrate.stage import calibrate_accuracy, calibrate_camera
from spotcal.core.transforms import Transform
from spotcal.detect.stage import detect
from spotcal.localise.stage import localise_dots
from spotcal.paths import rule_files
from spotcal.problems import EXIT_BAD_INPUT, read_problems
from spotcal.session.truth import load_truth
from spotcal.thesis.metrics import INCREMENTAL_COLUMNS


def detect_and_localise(session, results):
    detect(**{**rule_files("detect", session, results), "figures": None})
    localise_dots(**rule_files("localise_dots", session, results))
    return results


def calibrated(session, results, bootstrap=20):
    detect_and_localise(session, results)
    calibrate_camera(**rule_files("calibrate_camera", session, results), bootstrap=bootstrap)
    return json.loads((results / "calibration.json").read_text())


@pytest.fixture(scope="module")
def small_lab(make_session, tmp_path_factory):
    session = make_session("lab", 5, poses=9, frames=3)
    results = tmp_path_factory.mktemp("results") / "lab"
    return session, results, calibrated(session, results)


def test_calibration_json_has_the_contract_fields(small_lab):
    session, results, doc = small_lab
    assert doc["session"] == "lab" and doc["method"] in doc["methods"]
    assert set(doc["methods"]) == {
        "method1_pose_based",
        "method2_point_pairs",
        "method3_centres_pnp",
        "refined_all_dots",
        *HAND_EYE,
        *ROBOT_WORLD,
    }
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


def test_incremental_ros_and_text_outputs_agree(small_lab):
    _, results, doc = small_lab
    table = pd.read_csv(results / "incremental.csv")
    assert table.columns.tolist() == INCREMENTAL_COLUMNS
    assert table["poses"].tolist() == list(range(4, 10)) and table["step"].tolist() == list(range(1, 7))
    ros = yaml.safe_load((results / "camera_in_base.ros.yaml").read_text())
    assert ros["header"]["frame_id"] == "base" and ros["child_frame_id"] == "camera"
    r, t = ros["transform"]["rotation"], ros["transform"]["translation"]
    from_ros = Transform.from_xyz_quat([t["x"], t["y"], t["z"]], [r["x"], r["y"], r["z"], r["w"]], "camera", "base")
    matrix = np.loadtxt(results / "camera_in_base.txt")
    assert np.allclose(from_ros.matrix, doc["camera_in_base"], atol=1e-8)
    assert np.allclose(matrix, doc["camera_in_base"], atol=1e-8)


def test_rerun_is_byte_identical(small_lab, tmp_path):
    session, results, _ = small_lab
    again = tmp_path / "lab"
    again.mkdir()
    for name in ("frames.csv", "pose_positions.csv"):
        (again / name).write_bytes((results / name).read_bytes())
    calibrate_camera(**rule_files("calibrate_camera", session, again), bootstrap=20)
    for name in ("calibration.json", "incremental.csv", "camera_in_base.ros.yaml", "camera_in_base.txt"):
        assert (again / name).read_bytes() == (results / name).read_bytes(), name


def test_accuracy_has_both_bounds(small_lab):
    session, results, _ = small_lab
    calibrate_accuracy(**rule_files("calibrate_accuracy", session, results), trials=10)
    accuracy = json.loads((results / "accuracy.json").read_text())
    assert accuracy["ideal"]["translation_rms_mm"] > 0 and "refined_all_dots" in accuracy["methods"]
    biased = accuracy["ideal_with_detector_bias"]
    assert accuracy["ideal"]["noise"]["floor_px"] == 0 and biased["noise"]["floor_px"] > 0
    assert biased["trials"] == accuracy["ideal"]["trials"] == 10
    error = accuracy["methods"]["refined_all_dots"]["translation_error_mm"]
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
    files = {**rule_files("calibrate_accuracy", measured, results), "accuracy": tmp_path / "accuracy.json"}
    calibrate_accuracy(**{**files, "truth_dots": []}, trials=10)
    accuracy = json.loads((tmp_path / "accuracy.json").read_text())
    assert set(accuracy) == {"session", "method", "methods", "recommended_error_in_sigma"}
    assert accuracy["methods"]["refined_all_dots"]["translation_error_mm"] > 0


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
    frames = pd.read_csv(results / "frames.csv")
    row = int(np.flatnonzero(frames["status"] == "ok")[2])
    frames["u3"] = frames["u3"].astype(object)
    frames.loc[row, "u3"] = "n/a"
    bad = tmp_path / "lab"
    bad.mkdir()
    frames.to_csv(bad / "frames.csv", index=False)
    with pytest.raises(SystemExit) as stop:
        calibrate_camera(
            **{**rule_files("calibrate_camera", session, bad), "pose_positions": results / "pose_positions.csv"},
            bootstrap=5,
        )
    assert stop.value.code == EXIT_BAD_INPUT
    [problem] = read_problems(bad / "problems.csv")
    assert problem.file.endswith("frames.csv") and problem.row == row + 1 and "u3" in problem.message


@pytest.mark.slow  # ten seconds of rendering and fitting: CI runs it
def test_plate_in_effector_is_estimated_when_the_session_says_it_is_not_known(make_session, tmp_path):
    session = make_session("lab", 8, poses=12, frames=2, plate_offset_m=0.005, plate_offset_deg=2.0)
    doc = calibrated(session, tmp_path / "lab")
    truth = load_truth(session)
    assert doc["plate_in_effector_estimated"] is True
    refined = Transform.from_matrix(doc["camera_in_base"], "camera", "base").distance_to(truth.camera_in_base)
    thesis = Transform.from_matrix(doc["methods"]["method3_centres_pnp"]["camera_in_base"], "camera", "base")
    plate = Transform.from_matrix(doc["plate_in_effector"], "plate", "effector").distance_to(truth.plate_in_effector)
    assert refined[0] < 0.0015 and refined[1] < 0.1
    assert plate[0] < 0.0015 and plate[1] < 0.2
    assert thesis.distance_to(truth.camera_in_base)[0] > 2 * refined[0]  # the stated plate biases method 3
