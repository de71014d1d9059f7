"""The arm's correction for robot software (spotcal.export.correction, `spotcal correct-pose`): the
exported file and the command correct a reading exactly as the calibration's own model
(`ArmCorrection.apply`) does, and the other export files keep the plain answer."""

from dataclasses import replace

import numpy as np
import pytest
import yaml

from spotcal.calibrate.arm import ArmCorrection
from spotcal.calibrate.synthetic import random_rig, synthetic_point_data
from spotcal.calibrate.weighting import NoiseModel
from spotcal.cli import main
from spotcal.core.errors import EXIT_BAD_INPUT
from spotcal.core.io import write_json
from spotcal.core.rotations import from_matrices, to_matrices
from spotcal.export.correction import correct_reading
from spotcal.export.stage import export_answer
from spotcal.paths import EXPORT

RNG = np.random.default_rng(7)
CORRECTED = np.array([[0, 1, 0, 0.05], [1, 0, 0, 0.01], [0, 0, -1, 0.12], [0, 0, 0, 1.0]])
PLAIN = np.array([[0, 1, 0, 0.052], [1, 0, 0, 0.009], [0, 0, -1, 0.121], [0, 0, 0, 1.0]])


@pytest.fixture(scope="module")
def data():
    rig = random_rig("eye_in_hand", np.random.default_rng(3), poses=12)
    return synthetic_point_data(rig, NoiseModel(0.0, 0.1, 2e-4, np.radians(0.02)), np.random.default_rng(4))


@pytest.fixture(params=["affine", "affine_rotation"])
def exported(request, data, tmp_path):
    """An eye-in-hand calibration.json whose arm model is a random ``affine`` or ``affine_rotation``, exported."""
    start = ArmCorrection.zero(request.param, data.effector_in_base)
    correction = start.moved(RNG.normal(scale=0.01, size=start.size))
    sigma = {"rotation_deg": [0.1, 0.1, 0.1], "translation_mm": [0.5, 0.5, 0.5]}
    write_json(
        tmp_path / "calibration.json",
        {
            "session": "arm",
            "camera_in_effector": CORRECTED,
            "target_in_base": np.eye(4),
            "uncertainty": {"rotation_deg": [0.01] * 3, "translation_mm": [0.1] * 3},
            "arm_model": {
                "name": correction.name,
                "what": "a random correction",
                "parameters": correction.parameters(),
                "plain": {"camera_in_effector": PLAIN, "target_in_base": np.eye(4), "uncertainty": sigma},
            },
        },
    )
    export_answer(tmp_path / "calibration.json", **{k: tmp_path / name for k, (_, name) in EXPORT.items()})
    return correction, tmp_path / "export"


def test_the_exported_correction_corrects_a_reading_as_the_calibration_does(exported, data):
    correction, out = exported
    document = yaml.safe_load((out / "arm_correction.yaml").read_text())
    expected = correction.apply(data).effector_in_base
    found = np.stack([correct_reading(document, reading) for reading in data.effector_in_base])
    np.testing.assert_allclose(found, expected, atol=1e-12)
    assert not np.allclose(found, data.effector_in_base, atol=1e-6)  # it moved them: the test can fail
    np.testing.assert_allclose(document["corrected_answer"]["camera_in_effector"], CORRECTED)


def test_the_other_export_files_keep_the_plain_answer(exported):
    _, out = exported
    pose = yaml.safe_load((out / "camera_pose.yaml").read_text())
    assert [pose["translation_m"][k] for k in "xyz"] == pytest.approx(PLAIN[:3, 3])
    assert pose["sigma_1"]["translation_mm"] == {"x": 0.5, "y": 0.5, "z": 0.5}
    assert "arm_correction.yaml" in (out / "README.txt").read_text()


def test_correct_pose_gives_the_corrected_reading_in_the_units_and_convention_given(exported, data, capsys):
    correction, out = exported
    reading = data.effector_in_base[5]
    abc = from_matrices(reading[:3, :3], "kuka-abc")[0]
    pose = [*(reading[:3, 3] * 1e3), *abc]
    code = main(["correct-pose", str(out / "arm_correction.yaml"), "--pose", *map(str, pose), "--units", "mm",
                 "--rotation", "kuka-abc"])  # fmt: skip
    comment, line = capsys.readouterr().out.strip().splitlines()
    assert code == 0 and "base frame" in comment and "in mm" in comment
    numbers = np.array(line.split(), float)
    expected = correction.effector_in_base(reading[None])[0]
    np.testing.assert_allclose(numbers[:3], expected[:3, 3] * 1e3, atol=1e-6)
    np.testing.assert_allclose(to_matrices(numbers[3:], "kuka-abc")[0], expected[:3, :3], atol=1e-8)


def test_correct_pose_refuses_a_file_that_is_not_a_correction_naming_it(tmp_path, capsys):
    wrong = tmp_path / "camera_pose.yaml"
    wrong.write_text("pose: camera_in_base\n")
    code = main(["correct-pose", str(wrong), "--pose", "0", "0", "0", "0", "0", "0", "1"])
    assert code == EXIT_BAD_INPUT and str(wrong) in capsys.readouterr().err


def test_a_plain_model_leaves_the_reading_as_it_is(data):
    document = {"model": "plain", "formula": "none"}
    np.testing.assert_array_equal(correct_reading(document, data.effector_in_base[0]), data.effector_in_base[0])
    scaled = replace(ArmCorrection.zero("target_scale", data.effector_in_base), values=np.array([0.01]))
    np.testing.assert_array_equal(scaled.effector_in_base(data.effector_in_base), data.effector_in_base)


def test_where_no_arm_model_was_chosen_the_export_is_the_recommended_answer(tmp_path):
    write_json(
        tmp_path / "calibration.json",
        {
            "session": "plain",
            "camera_in_base": CORRECTED,
            "uncertainty": {"rotation_deg": [0.01] * 3, "translation_mm": [0.1] * 3},
            "arm_model": {
                "name": "plain",
                "parameters": {},
                "plain": {
                    "camera_in_base": CORRECTED,
                    "uncertainty": {"rotation_deg": [1] * 3, "translation_mm": [9] * 3},
                },
            },
        },
    )
    export_answer(tmp_path / "calibration.json", **{k: tmp_path / name for k, (_, name) in EXPORT.items()})
    pose = yaml.safe_load((tmp_path / "export" / "camera_pose.yaml").read_text())
    assert pose["sigma_1"]["translation_mm"] == {"x": 0.1, "y": 0.1, "z": 0.1}  # the grown 1σ, not the plain fit's
    correction = yaml.safe_load((tmp_path / "export" / "arm_correction.yaml").read_text())
    assert correction["model"] == "plain" and correction["formula"].startswith("none")


def test_a_joint_offset_model_is_exported_as_offsets_to_subtract_and_refused_for_a_cartesian_reading(tmp_path, capsys):
    """Issue 25: joint offsets correct the controller's joint angles, not a pose: the file says how
    (the offsets with their 1σ, the joints not fitted and why) and `correct-pose` names that."""
    offsets = {"joints": ["q2", "q3"], "offsets_deg": [0.05, -0.02], "not_fitted": {"q1": "the camera's turn"}}
    write_json(
        tmp_path / "calibration.json",
        {
            "session": "joints",
            "camera_in_base": CORRECTED,
            "uncertainty": {"rotation_deg": [0.01] * 3, "translation_mm": [0.1] * 3},
            "arm_model": {
                "name": "joint_offsets",
                "parameters": offsets,
                "sigma": {"offsets_deg": [0.01, 0.01]},
                "plain": {"camera_in_base": PLAIN, "uncertainty": {"rotation_deg": [1] * 3, "translation_mm": [9] * 3}},
            },
        },
    )
    export_answer(tmp_path / "calibration.json", **{k: tmp_path / name for k, (_, name) in EXPORT.items()})
    document = yaml.safe_load((tmp_path / "export" / "arm_correction.yaml").read_text())
    assert document["formula"].startswith("q' = q - offsets_deg") and document["offsets_deg"] == [0.05, -0.02]
    assert document["sigma_1"] == {"offsets_deg": [0.01, 0.01]} and document["not_fitted"] == offsets["not_fitted"]
    code = main(["correct-pose", str(tmp_path / "export" / "arm_correction.yaml"), "--pose", *"0 0 0 0 0 0 1".split()])
    assert code == EXIT_BAD_INPUT and "joint angles" in capsys.readouterr().err
