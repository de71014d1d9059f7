"""The calibrate stage's checks of its input (issue 7): enough poses, plate centres off a line."""

import numpy as np
import pytest

from fixtures.small import small_session
from spotcal.calibrate.checks import (
    REFUSE_ROTATION_DEG,
    WARN_ROTATION_DEG,
    check_calibration_geometry,
    check_motion,
    geometry_conditioning,
    motion_spread,
    require_poses,
)
from spotcal.calibrate.observations import first_effector_per_pose
from spotcal.calibrate.synthetic import random_rig, restricted_rig
from spotcal.core.errors import SessionError
from spotcal.detect.checks import check_session_input
from spotcal.problems import Recorder
from spotcal.session.load import load_session


@pytest.mark.parametrize("n, ok", [(3, False), (4, True)])
def test_calibration_needs_four_poses(n, ok):
    if ok:
        require_poses(n, "poses.csv")
    else:
        with pytest.raises(SessionError, match="only 3 usable pose"):
            require_poses(n, "poses.csv")


def _cloud(extent_m, n=17, seed=0):
    return np.random.default_rng(seed).uniform(-0.5, 0.5, (n, 3)) * extent_m + [0.8, 0.0, 0.2]


def test_well_spread_centres_pass_and_coplanar_ones_too():
    assert geometry_conditioning(_cloud([0.4, 0.6, 0.3])) == (pytest.approx(1.2, abs=0.5), "")
    condition, message = geometry_conditioning(_cloud([0.4, 0.6, 0.0]))  # one plane is enough for PnP
    assert message == "" and condition < 3


def test_thin_spread_warns_with_the_numbers():
    condition, message = geometry_conditioning(_cloud([0.6, 0.08, 0.0]))
    assert message.startswith("warning:") and "mm" in message and 5 < condition < 100


@pytest.mark.parametrize(
    "extent, shape", [([0.6, 0.004, 0.004], "nearly collinear"), ([0.005, 0.005, 0.005], "nearly coincide")]
)
def test_degenerate_centres_are_refused(extent, shape):
    with pytest.raises(SessionError, match=shape):
        geometry_conditioning(_cloud(extent), path="poses.csv")


def test_conditioning_does_not_depend_on_where_the_points_are_or_how_they_are_turned():
    points = _cloud([0.4, 0.2, 0.1])
    turned = points @ np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]]).T + [5, -3, 1]
    assert geometry_conditioning(turned)[0] == pytest.approx(geometry_conditioning(points)[0])


def test_the_default_lab_session_passes_every_check_with_room_to_spare(lab_session):
    session, found = load_session(lab_session), Recorder("calibrate")
    centres = np.stack(
        [(e @ session.plate.in_effector.matrix)[:3, 3] for e in first_effector_per_pose(session).values()]
    )
    assert check_session_input(session, found) == set()
    check_calibration_geometry(session, centres, "frames.csv", found)
    assert found.problems == [] and len(session.poses) == 17
    assert geometry_conditioning(centres)[0] < 3  # warn at 10


def test_too_few_poses_with_detected_dots_blames_frames_csv(tmp_path):
    session = small_session(tmp_path / "s")  # 5 poses in poses.csv
    with pytest.raises(SessionError, match="only 3 usable pose") as refused:
        check_calibration_geometry(
            session, _cloud([0.4, 0.6, 0.3], n=3), tmp_path / "frames.csv", Recorder("calibrate")
        )
    assert refused.value.path.name == "frames.csv"


# Degenerate arm motions (issue 29, item 4): refused or warned on both setups, naming what to add.
SETUPS = ["eye_to_hand", "eye_in_hand"]


def _chain(setup, motion, degrees=30.0, seed=3):
    rng = np.random.default_rng(seed)
    rig = random_rig(setup, rng, poses=12) if motion == "good" else restricted_rig(setup, rng, motion, 12, degrees)
    return rig.chain()


@pytest.mark.parametrize("setup", SETUPS)
@pytest.mark.parametrize("mount_known", [False, True])
def test_pure_translations_are_refused_naming_the_motion_to_add(setup, mount_known):
    with pytest.raises(SessionError, match=r"translations only .* about two or more non-parallel axes") as caught:
        check_motion(_chain(setup, "translations"), setup, mount_known, "poses.csv")
    assert "add poses with the" in str(caught.value) and "about two different axes" in str(caught.value)


@pytest.mark.parametrize("setup", SETUPS)
def test_rotations_about_one_axis_are_refused_with_the_axis(setup):
    frame = {"eye_to_hand": "base", "eye_in_hand": "effector"}[setup]
    with pytest.raises(SessionError, match=rf"turns about one axis only .* of the {frame} frame"):
        check_motion(_chain(setup, "one_axis"), setup, False, "poses.csv")
    assert check_motion(_chain(setup, "one_axis"), setup, True, "poses.csv") == ""  # a known mount fixes it


@pytest.mark.parametrize("setup", SETUPS)
def test_little_rotation_about_a_second_axis_is_warned_and_enough_is_not(setup):
    largest, off_axis, _ = motion_spread(_chain(setup, "little_rotation", 6.0))
    assert REFUSE_ROTATION_DEG < off_axis < WARN_ROTATION_DEG
    message = check_motion(_chain(setup, "little_rotation", 6.0), setup, False, "poses.csv")
    assert message.startswith("warning: the arm turns little about a second axis") and "add poses" in message
    assert check_motion(_chain(setup, "good"), setup, False, "poses.csv") == ""
