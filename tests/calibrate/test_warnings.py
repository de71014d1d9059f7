"""Issue 15's must-show: from 8 poses x 3 frames of a good simulated session, the classic mistakes
in poses.csv are refused or warned with their cause named, through the stages the workflow runs;
the clean copy, and the twin's default sessions, get no warning."""

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from fixtures.stages import calibrate_session
from spotcal.problems import read_problems
from spotcal.session.importer import poses_table
from spotcal.session.load import load_session
from spotcal.sim import simulate_session

ROOT = Path(__file__).resolve().parents[2]
DEFAULTS = yaml.safe_load((ROOT / "config" / "demo.yaml").read_text())["simulated_sessions"]
DEFAULT_CALIBRATIONS = [n for n, o in DEFAULTS.items() if o["scenario"] in ("lab", "charuco", "chessboard")]
POSE = ["x", "y", "z", "qx", "qy", "qz", "qw"]
DERANGEMENT = [3, 7, 0, 5, 1, 6, 2, 4]  # no pose keeps its reading, and no one-pose shift


def as_positions(folder) -> pd.DataFrame:
    """poses.csv of the session with its joint readings written as x, y, z, qx, qy, qz, qw."""
    session = load_session(folder)
    return poses_table(list(session.frames["file"]), list(session.frames["pose"]), session.effector_in_base)


def millimetres(table):
    table[POSE[:3]] *= 1000
    return table


def w_first(table):
    table[POSE[3:]] = table[["qw", "qx", "qy", "qz"]].to_numpy()
    return table


def conjugated(table):
    table[["qx", "qy", "qz"]] *= -1
    return table


def shuffled(table):
    readings = table.groupby("pose").head(1).set_index("pose")[POSE]
    table[POSE] = readings.iloc[DERANGEMENT].to_numpy()[table["pose"].to_numpy()]
    return table


def degrees(table):
    joints = [c for c in table.columns if c[0] == "q" and c[1:].isdigit()]
    table[joints] = np.degrees(table[joints])
    return table


MISTAKES = {
    "clean": (as_positions, lambda t: t),
    "millimetres": (as_positions, millimetres),
    "w_first": (as_positions, w_first),
    "shuffled": (as_positions, shuffled),
    "conjugated": (as_positions, conjugated),
    "degrees": (lambda folder: pd.read_csv(folder / "poses.csv"), degrees),
}


@pytest.fixture(scope="module")
def good(make_session):
    return make_session("lab", 7, poses=8, frames=3)


def calibrate_with(good, tmp_path, mistake):
    """calibration.json (None where refused) and problems.csv's rows of ``good`` with ``mistake``."""
    read, change = MISTAKES[mistake]
    folder, out = tmp_path / "raw" / "lab", tmp_path / "results"
    shutil.copytree(good, folder)
    change(read(good)).to_csv(folder / "poses.csv", index=False, float_format="%.9f")
    try:
        found = calibrate_session(folder, out)
    except SystemExit:
        found = None
    return found, read_problems(out / "problems.csv")


@pytest.mark.parametrize(
    "mistake, cause",
    [
        ("clean", None),
        ("w_first", "the quaternions are written w-first"),
        ("shuffled", "are the readings shuffled between poses?"),
        ("degrees", "the joint angles are in degrees"),
        ("conjugated", "the quaternions are conjugated"),
    ],
)
def test_a_mistake_in_the_readings_is_warned_with_its_cause_and_the_clean_copy_is_not(good, tmp_path, mistake, cause):
    found, problems = calibrate_with(good, tmp_path, mistake)
    far = [p for p in problems if "farther than any lab" in p.message]
    if found is None and far and mistake == "degrees":  # a camera beyond any lab is refused, by the cause
        assert far[0].file.endswith("poses.csv") and cause in far[0].message, far
        return
    assert found is not None, problems
    if cause is None:
        assert found["warnings"] == []
        return
    assert cause in found["warnings"][0], found["warnings"]
    assert any("at the largest the noise model allows" in w for w in found["warnings"])


def test_positions_in_millimetres_are_refused_naming_poses_csv_and_the_row(good, tmp_path):
    found, problems = calibrate_with(good, tmp_path, "millimetres")
    assert found is None
    (problem,) = problems  # the loader's range check, before any stage reads a pose
    assert problem.file.endswith("poses.csv") and problem.row == 1 and "millimetres given as metres?" in problem.message


@pytest.mark.slow
@pytest.mark.parametrize("name", DEFAULT_CALIBRATIONS)
def test_none_of_the_twins_default_calibration_sessions_gets_a_warning(name, tmp_path):
    """config/config.yaml's calibration sessions as the workflow simulates them (~1 min each)."""
    options = dict(DEFAULTS[name])
    folder = tmp_path / name
    simulate_session(folder, options.pop("scenario"), options.pop("seed"), **options)
    found = calibrate_session(folder, tmp_path / "results")
    assert found["warnings"] == [], found["warnings"]


def test_the_default_lab_session_gets_no_warning(lab_session, tmp_path):
    """The default lab's 17 poses x 10 frames (without its colour noise: the slow test below has it)."""
    assert calibrate_session(lab_session, tmp_path / "results")["warnings"] == []
