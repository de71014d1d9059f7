"""Intrinsics from the session's own board views (issue 13 item 3): the true camera within 3x its
1 sigma on rendered sessions, a given camera used as given, observations instead of images."""

import json

import numpy as np
import pandas as pd
import pytest

from spotcal.detect.stage import detect
from spotcal.intrinsics.outputs import read_camera_json
from spotcal.intrinsics.stage import estimate_intrinsics
from spotcal.paths import rule_files
from spotcal.problems import EXIT_BAD_INPUT, read_problems
from spotcal.session.truth import load_target_truth

PARAMETERS = ("fx", "fy", "cx", "cy")


def run(folder, results):
    detect(**rule_files("detect", folder, results))
    return estimate_intrinsics(**rule_files("intrinsics", folder, results))


def errors_in_sigma(doc, truth_camera) -> dict:
    errors = {k: (doc[k] - getattr(truth_camera, k)) / doc["sigma"][k] for k in PARAMETERS}
    errors["dist"] = (np.array(doc["dist"]) - truth_camera.dist) / np.array(doc["sigma"]["dist"])
    return errors


@pytest.mark.slow
def test_charuco_views_give_the_true_camera_within_three_sigma(make_session, tmp_path):
    folder = make_session("charuco", 40, camera_in_session=False)
    doc = run(folder, tmp_path)
    assert doc["source"] == "estimated" and doc["views"] == 20 and doc["rms_px"] < 0.1
    errors = errors_in_sigma(doc, load_target_truth(folder).camera)
    assert all(abs(errors[k]) < 3 for k in PARAMETERS), errors
    assert np.all(np.abs(errors["dist"]) < 3), errors
    assert read_camera_json(tmp_path / "camera.json").fx == pytest.approx(doc["fx"], rel=1e-9)
    figures = json.loads((tmp_path / "intrinsics_figures.json").read_text())
    assert [f["file"] for f in figures] == ["plots/intrinsics_views.png", "plots/intrinsics_residuals.png"]


@pytest.mark.slow
def test_chessboard_views_eye_in_hand_give_the_true_focal_lengths_and_centre(make_session, tmp_path):
    """The chessboard detector's corners carry a small common bias (docs/detection.md), which
    OpenCV's 1 sigma leaves out; focal lengths and principal point still come within 3 sigma."""
    folder = make_session("chessboard", 41, setup="eye_in_hand", camera_in_session=False)
    doc = run(folder, tmp_path)
    errors = errors_in_sigma(doc, load_target_truth(folder).camera)
    assert all(abs(errors[k]) < 3 for k in PARAMETERS), errors
    assert doc["rms_px"] < 0.1 and len(doc["per_view"]) == doc["views"] == 20


def test_a_given_camera_is_used_as_given(make_session, tmp_path):
    folder = make_session("asymmetric_circles", 42, poses=6)
    doc = run(folder, tmp_path)
    truth = load_target_truth(folder).camera
    assert doc["source"] == "session.yaml" and doc["sigma"] is None and doc["distortion_estimated"] == []
    assert (doc["fx"], doc["fy"], doc["cx"], doc["cy"], tuple(doc["dist"])) == (
        truth.fx,
        truth.fy,
        truth.cx,
        truth.cy,
        truth.dist,
    )
    assert doc["rms_px"] < 0.1 and max(v["rms_px"] for v in doc["per_view"]) < 0.2


@pytest.mark.slow
def test_observations_without_images_give_the_camera_the_images_give(make_session, tmp_path):
    import shutil

    import yaml

    folder = make_session("charuco", 43, poses=8, camera_in_session=False)
    from_images = run(folder, tmp_path / "images")
    copy = tmp_path / "obs"
    shutil.copytree(folder, copy)
    shutil.rmtree(copy / "frames")
    pd.read_csv(tmp_path / "images" / "points.csv").drop(columns="pose").to_csv(copy / "observations.csv", index=False)
    doc = yaml.safe_load((copy / "session.yaml").read_text())
    doc.update(observations="observations.csv", camera={"width": 768, "height": 576})
    (copy / "session.yaml").write_text(yaml.safe_dump(doc))
    poses = pd.read_csv(copy / "poses.csv").assign(file="")
    poses.to_csv(copy / "poses.csv", index=False)
    from_observations = run(copy, tmp_path / "observations")
    for key in (*PARAMETERS, "rms_px"):
        assert from_observations[key] == pytest.approx(from_images[key], rel=1e-9)


def test_too_few_views_are_a_problem_not_a_crash(make_session, tmp_path):
    folder = make_session("charuco", 44, poses=2, camera_in_session=False)
    detect(**rule_files("detect", folder, tmp_path))
    with pytest.raises(SystemExit) as stopped:
        estimate_intrinsics(**rule_files("intrinsics", folder, tmp_path))
    assert stopped.value.code == EXIT_BAD_INPUT
    (problem,) = read_problems(tmp_path / "problems.csv")
    assert problem.stage == "intrinsics" and "at least 3" in problem.message
