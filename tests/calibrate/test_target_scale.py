"""A target whose size is stated wrong is named with its factor, and an answer farther than any
lab is refused (issue 29, "Scale"; docs/robustness.md). Twin chessboards, both setups, the square
stated 1 %, 3 % and 10 % large; the good session beside them gets no such warning; the real kuka2
session with its square 3 % off (../shared/real, skipped where absent)."""

import re
import shutil

import numpy as np
import pytest
import yaml

from fixtures.real import kuka2_session, real_dataset
from fixtures.stages import calibrate_session
from spotcal.calibrate import plausibility
from spotcal.calibrate.point_pipeline import SCALE_WARNING
from spotcal.core.errors import SessionError
from spotcal.core.transforms import Transform
from spotcal.sim import simulate_session

NAMED = re.compile(r"The chessboard's squares look ([\d.]+) ± ([\d.]+) % (larger|smaller) than stated")
KUKA2 = real_dataset("kuka2_eyeinhand")


def stated_square(folder, factor):
    square = yaml.safe_load((folder / "session.yaml").read_text())["target"]["square"]
    text = (folder / "session.yaml").read_text()
    (folder / "session.yaml").write_text(text.replace(f"square: {square}", f"square: {square * factor!r}", 1))


def scale_named(found) -> tuple[float, float] | None:
    """(percent, 1σ percent) the warnings name the target's scale off by (signed: + larger), or None."""
    for warning in found["warnings"]:
        match = NAMED.search(warning)
        if match:
            sign = 1 if match.group(3) == "larger" else -1
            return sign * float(match.group(1)), float(match.group(2))
    return None


def test_the_scale_sentence_gives_the_factor_at_the_precision_of_its_sigma():
    sentence = plausibility.scale_warning("chessboard", 1.0302, 0.0021)
    assert sentence.startswith("The chessboard's squares look 3.0 ± 0.2 % larger than stated")
    assert "measure the print and correct target/square in session.yaml" in sentence
    assert "look 2.94 ± 0.07 % smaller" in plausibility.scale_warning("chessboard", 0.97064, 0.0007)
    assert plausibility.scale_warning("circles", 1.01, 0.001).startswith("The circle grid's spacing looks 1.0 ±")


def test_a_camera_farther_than_any_lab_is_refused_naming_the_units_to_check(tmp_path):
    near = Transform.from_rotation_translation(np.eye(3), [1.2, 0.3, 0.9], "camera", "base")
    plausibility.check_camera_distance({"a": near}, "chessboard", tmp_path)
    far = Transform.from_rotation_translation(np.eye(3), [0.0, 655.0, 1.0], "camera", "effector")
    with pytest.raises(SessionError, match=r"session.yaml: the calibration puts the camera 655 m from the flange") as e:
        plausibility.check_camera_distance({"a": near, "b": far}, "charuco", tmp_path)
    assert "(camera_in_effector of b)" in e.value.message and "target/square and target/marker" in e.value.message
    cause = f"{plausibility.MOST_LIKELY}{plausibility.DEGREES}: the rotations between poses ..."
    with pytest.raises(SessionError, match=r"poses.csv: .*; not exported: most likely the joint angles are in degrees"):
        plausibility.check_camera_distance({"b": far}, "charuco", tmp_path, ["Other.", cause])


@pytest.fixture(scope="module", params=["eye_to_hand", "eye_in_hand"])
def twin(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp("scale") / f"chessboard_{request.param}"
    simulate_session(folder, "chessboard", 2, poses=10, setup=request.param, megapixels=0.3)
    return folder


@pytest.mark.slow
@pytest.mark.parametrize("factor", [1.0, 1.01, 1.03, 1.10])
def test_a_square_stated_off_is_named_with_its_factor(twin, factor, tmp_path):
    folder = tmp_path / twin.name
    shutil.copytree(twin, folder)
    stated_square(folder, factor)
    found = calibrate_session(folder, tmp_path / "results", bootstrap=0)
    scale = found["arm_model"]["target_scale"]
    true_percent = (1 / factor - 1) * 100  # the print against what session.yaml states
    assert abs(scale["value"] - 1 / factor) < 4 * scale["sigma"] + 2e-4, scale
    named = scale_named(found)
    resolved = abs(true_percent) > 100 * max(2 * SCALE_WARNING[0] * scale["sigma"], 2 * SCALE_WARNING[1])
    if factor == 1.0:
        assert named is None, found["warnings"]
    elif factor >= 1.03 or resolved:  # 3 % and more must be named; 1 % where its 1σ resolves it
        assert named is not None, (scale, found["warnings"])
        assert abs(named[0] - true_percent) < 4 * named[1] + 0.05, (named, true_percent)
    print(f"{twin.name} x{factor}: scale {scale['value']:.5f} ± {scale['sigma']:.5f}, named {named}")


@pytest.mark.skipif(KUKA2 is None, reason="../shared/real/kuka2_eyeinhand is absent (real data, not in the repo)")
@pytest.mark.slow
def test_the_real_kuka2_session_with_its_square_three_percent_off_is_named(tmp_path):
    folder = kuka2_session(KUKA2, tmp_path / "raw" / "kuka2")
    stated_square(folder, 1.03)
    found = calibrate_session(folder, tmp_path / "results", bootstrap=0)
    # kuka2 as given measures s = 0.966 ± 0.015 already (docs/calibration.md: its arm's translations
    # look 3 % short), not named at 2.3σ; the square stated 3 % large moves it ~3 % further
    named = scale_named(found)
    assert named is not None and named[0] < -3.0, found["warnings"]
