"""The calibrate stage's checks of its input (issue 7): enough poses, plate centres off a line."""

import numpy as np
import pytest

from fixtures.small import small_session
from spotcal.calibrate.checks import check_calibration_geometry, geometry_conditioning, require_poses
from spotcal.calibrate.observations import first_effector_per_pose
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
