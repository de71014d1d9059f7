"""One-point targets (`spotcal.calibrate.one_point`, issue 25 item 5): a single point seen by a 3-D
camera calibrates the sensor and the point's place on the mount; in pixels only it is refused with
the poses it would need."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy.spatial.transform import Rotation

from spotcal.calibrate.one_point import calibrate_one_point, linear_start, poses_for_pixels
from spotcal.calibrate.refine import local_error
from spotcal.calibrate.synthetic import random_rig, synthetic_point_data
from spotcal.calibrate.weighting import NoiseModel
from spotcal.cli import main
from spotcal.core.errors import SessionError
from spotcal.core.transforms import Transform
from spotcal.problems import read_problems
from spotcal.report.stage import report_session
from spotcal.session.targets import mount_placeholder
from spotcal.session.write import write_session_files

NOISE = NoiseModel(0.0, 0.1, 2e-4, np.radians(0.02))  # 0.1 px, the arm's 0.2 mm and 0.02° per axis
DEPTH_M = 5e-4  # the 3-D camera's depth 1σ
SENSOR = {"eye_to_hand": "camera_in_base", "eye_in_hand": "camera_in_effector"}
MOUNT = {"eye_to_hand": "target_in_effector", "eye_in_hand": "target_in_base"}


def one_point(setup, seed, poses=15, depth=True):
    rig = random_rig(setup, np.random.default_rng(seed), poses=poses, target_points_m=np.zeros((1, 3)))
    return rig, synthetic_point_data(rig, NOISE, np.random.default_rng(seed + 100), depth_m=DEPTH_M if depth else None)


def test_the_linear_start_is_exact_on_exact_data():
    rig = random_rig("eye_to_hand", np.random.default_rng(1), poses=6, target_points_m=np.zeros((1, 3)))
    chain = rig.chain()
    in_camera = np.linalg.inv(rig.sensor.matrix) @ chain @ rig.mount.matrix
    sensor, point = linear_start(chain, in_camera[:, :3, 3])
    np.testing.assert_allclose(sensor, rig.sensor.matrix, atol=1e-9)
    np.testing.assert_allclose(point, rig.mount.matrix[:3, 3], atol=1e-9)


@pytest.mark.parametrize("setup", ["eye_to_hand", "eye_in_hand"])
def test_the_camera_and_the_point_come_back_within_their_1_sigma(setup):
    """Over 10 seeds, each of the sensor's 6 and the point's 3 components: about 68 % of the errors
    within 1σ (the 1σ neither too small nor too large) and none beyond 3.5σ."""
    z = []
    for seed in range(10):
        rig, data = one_point(setup, seed)
        found = calibrate_one_point("twin", data, rig.camera, mount_placeholder(setup), False)
        sensor = Transform.from_matrix(found[SENSOR[setup]], "camera", rig.sensor.parent)
        sigma = found["uncertainty"]
        sigma_sensor = np.r_[np.radians(sigma["rotation_deg"]), np.asarray(sigma["translation_mm"]) * 1e-3]
        point_error = np.asarray(found[MOUNT[setup]])[:3, 3] - rig.mount.matrix[:3, 3]
        sigma_point = np.asarray(sigma[MOUNT[setup]]["translation_mm"]) * 1e-3
        z.append(np.r_[local_error(sensor, rig.sensor) / sigma_sensor, point_error / sigma_point])
    z = np.abs(np.array(z))
    assert 0.55 <= (z < 1).mean() <= 0.85 and z.max() < 3.5, np.round(z, 2)


def test_pixels_only_are_refused_with_the_poses_they_would_need():
    rig, data = one_point("eye_to_hand", 0, depth=False)
    with pytest.raises(SessionError, match=r"at least 5 poses") as refused:
        calibrate_one_point("twin", data, rig.camera, mount_placeholder("eye_to_hand"), False)
    assert "x, y, z in observations.csv" in str(refused.value)
    assert poses_for_pixels(mount_known=False) == 5 and poses_for_pixels(mount_known=True) == 3


def test_poses_that_never_turn_the_arm_are_refused():
    rig, data = one_point("eye_to_hand", 2)
    translated = data.effector_in_base.copy()
    translated[:, :3, :3] = translated[0, :3, :3]  # the same orientation at every pose
    with pytest.raises(SessionError, match="turn about two different axes"):
        calibrate_one_point(
            "twin", data.__class__(**{**data.__dict__, "effector_in_base": translated}), rig.camera,
            mount_placeholder("eye_to_hand"), False,
        )  # fmt: skip


def write_one_point_session(folder, setup="eye_to_hand", seed=4, poses=12, depth=True):
    """A spotcal-session/2 folder of one point seen in observations.csv (pixels, and x, y, z with ``depth``)."""
    rig, data = one_point(setup, seed, poses, depth)
    camera = rig.camera
    quat = Rotation.from_matrix(data.effector_in_base[:, :3, :3]).as_quat()
    table = pd.DataFrame({"frame": range(poses), "pose": range(poses), "file": ""})
    for k, axis in enumerate("xyz"):
        table[axis] = data.effector_in_base[:, k, 3]
    for k, axis in enumerate(("qx", "qy", "qz", "qw")):
        table[axis] = quat[:, k]
    observations = pd.DataFrame(
        {"frame": range(poses), "point": 0, "u": data.pixels_px[:, 0, 0], "v": data.pixels_px[:, 0, 1]}
    )
    if depth:
        for k, axis in enumerate("xyz"):
            observations[axis] = data.points_in_camera_m[:, 0, k]
    doc = {
        "format": "spotcal-session/2",
        "setup": setup,
        "target": {"type": "points", "points": "target_points.csv"},
        "camera": {k: getattr(camera, k) for k in ("width", "height", "fx", "fy", "cx", "cy")}
        | {"dist": list(camera.dist)},
        "observations": "observations.csv",
    }
    points = pd.DataFrame({"point": [0], "x": [0.0], "y": [0.0], "z": [0.0]})
    write_session_files(folder, doc, table, {"target_points.csv": points, "observations.csv": observations})
    return rig


def run_stages(folder, results):
    codes = [main([stage, str(folder), "--results-dir", str(results)]) for stage in ("detect", "intrinsics")]
    try:
        codes.append(main(["calibrate", str(folder), "--results-dir", str(results), "--bootstrap", "0"]))
    except SystemExit as stopped:
        codes.append(stopped.code)
    return codes


def test_a_one_point_session_with_3d_observations_reports_its_answer(tmp_path):
    rig = write_one_point_session(tmp_path / "raw" / "point")
    assert run_stages(tmp_path / "raw" / "point", tmp_path / "results") == [0, 0, 0]
    found = json.loads((tmp_path / "results" / "point" / "calibration.json").read_text())
    assert found["method"] == "points_3d_ls" and found["target_mount_orientation_estimated"] is False
    error_mm = np.linalg.norm(np.asarray(found["camera_in_base"])[:3, 3] - rig.sensor.translation_m) * 1e3
    assert error_mm < 4 * np.linalg.norm(found["uncertainty"]["translation_mm"]), error_mm
    assert found["validation"]["poses"] == 12 and found["validation"]["loo_mm_median"] < 2.0
    assert (tmp_path / "results" / "point" / "export" / "camera_pose.yaml").is_file()
    folder = tmp_path / "results" / "point"
    notebook = Path(__file__).resolve().parents[2] / "notebooks" / "report.py"
    report_session(notebook, folder / "report.ipynb", folder / "report.html", "point", folder.parent, tmp_path / "raw")
    page = (folder / "report.html").read_text()
    assert "The answer: camera_in_base" in page and "problem:" not in page
    assert "3-D points least squares" in page


def test_a_one_point_session_in_pixels_only_is_refused_naming_the_poses_needed(tmp_path):
    write_one_point_session(tmp_path / "raw" / "point", depth=False)
    assert run_stages(tmp_path / "raw" / "point", tmp_path / "results")[-1] == 3
    (problem,) = read_problems(tmp_path / "results" / "point" / "problems.csv")
    assert problem.stage == "calibrate" and "at least 5 poses" in problem.message


def test_a_one_point_session_without_its_camera_is_refused_at_the_intrinsics(tmp_path):
    folder = tmp_path / "raw" / "point"
    write_one_point_session(folder)
    doc = yaml.safe_load((folder / "session.yaml").read_text())
    doc["camera"] = {"width": doc["camera"]["width"], "height": doc["camera"]["height"]}
    (folder / "session.yaml").write_text(yaml.safe_dump(doc))
    assert main(["detect", str(folder), "--results-dir", str(tmp_path / "results")]) == 0
    with pytest.raises(SystemExit) as stopped:
        main(["intrinsics", str(folder), "--results-dir", str(tmp_path / "results")])
    assert stopped.value.code == 3
    (problem,) = read_problems(tmp_path / "results" / "point" / "problems.csv")
    assert "a one-point target cannot estimate the camera" in problem.message
