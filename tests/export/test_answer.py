"""The answer's exports (spotcal.export): each form, read back, is the calibration's own pose."""

import ast

import numpy as np
import pytest
import yaml

from spotcal.core.io import write_json
from spotcal.core.rotations import CONVENTIONS, columns, to_matrices
from spotcal.core.transforms import Transform
from spotcal.export.answer import Frames, ros_arguments
from spotcal.export.stage import export_answer
from spotcal.paths import EXPORT

CAMERA_IN_BASE = np.array([[0, 1, 0, 0.77], [1, 0, 0, 0.001], [0, 0, -1, 1.19], [0, 0, 0, 1.0]])


@pytest.fixture(params=["camera_in_base", "camera_in_effector"])
def exported(request, tmp_path):
    key = request.param
    write_json(
        tmp_path / "calibration.json",
        {
            "session": "lab",
            key: CAMERA_IN_BASE,
            "uncertainty": {"translation_mm": [0.1, 0.2, 0.3], "rotation_deg": [0.01, 0.02, 0.03]},
        },
    )
    export_answer(tmp_path / "calibration.json", **{k: tmp_path / name for k, (_, name) in EXPORT.items()})
    return key, tmp_path / "export"


def _matrix(translation, rotation):
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = rotation, translation
    return out


def test_the_yaml_and_the_ros_command_give_back_the_pose(exported):
    key, out = exported
    doc = yaml.safe_load((out / "camera_pose.yaml").read_text())
    t, q = doc["translation_m"], doc["rotation_quaternion_xyzw"]
    rotation = to_matrices([[q["x"], q["y"], q["z"], q["w"]]], "quat-xyzw")[0]
    np.testing.assert_allclose(_matrix([t["x"], t["y"], t["z"]], rotation), CAMERA_IN_BASE, atol=1e-9)
    assert doc["frame_id"] == {"camera_in_base": "base_link", "camera_in_effector": "tool0"}[key]
    assert doc["sigma_1"]["translation_mm"] == {"x": 0.1, "y": 0.2, "z": 0.3}
    line = (out / "static_transform.sh").read_text().splitlines()[-1].split()
    value = {line[i][2:]: float(line[i + 1]) for i in range(4, 18, 2)}
    rotation = to_matrices([[value["qx"], value["qy"], value["qz"], value["qw"]]], "quat-xyzw")[0]
    np.testing.assert_allclose(_matrix([value["x"], value["y"], value["z"]], rotation), CAMERA_IN_BASE, atol=1e-9)
    assert line[-4:] == ["--frame-id", doc["frame_id"], "--child-frame-id", "camera_optical_frame"]


def test_the_launch_file_is_python_with_the_same_arguments(exported):
    _, out = exported
    tree = ast.parse((out / "static_transform.launch.py").read_text())
    lists = [n for n in ast.walk(tree) if isinstance(n, ast.List)]
    arguments = [ast.literal_eval(e) for e in lists[-1].elts]
    command = (out / "static_transform.sh").read_text().splitlines()[-1].split()[4:]
    assert arguments == command


@pytest.mark.parametrize("convention", sorted(CONVENTIONS))
def test_every_controller_convention_reads_back_as_the_pose(exported, convention):
    _, out = exported
    row = yaml.safe_load((out / "controller.yaml").read_text())[convention]
    rotation = to_matrices([[row[c] for c in columns(convention)]], convention)[0]
    position = np.array([row["x_mm"], row["y_mm"], row["z_mm"]]) / 1e3
    np.testing.assert_allclose(_matrix(position, rotation), CAMERA_IN_BASE, atol=1e-9)


def test_frame_names_are_configurable():
    pose = Transform.from_matrix(CAMERA_IN_BASE, "camera", "base")
    assert ros_arguments(pose, Frames("world", "cam0_optical"))[-4:] == [
        "--frame-id",
        "world",
        "--child-frame-id",
        "cam0_optical",
    ]
