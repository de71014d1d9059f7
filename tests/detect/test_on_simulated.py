"""Detection on simulated sessions against their truth (issue 3, "Must show")."""

import numpy as np
import pytest

from spotcal.detect.accuracy import dot_errors_px, read_truth_dots, summary
from spotcal.detect.pipeline import detect_session
from spotcal.session.load import load_session
from spotcal.session.truth import load_truth

SMALL = {"poses": 8, "frames": 2}  # test_bad_input renders the same upside-down session (cached)
REASONS = {
    "unreadable",
    "wrong_size",
    "too_many_regions",
    "missing_green",
    "missing_red",
    "not_a_square",
    "glare",
    "upside_down",
    "not_needed",
    "pose_given_up",
}


def test_default_lab_session_every_frame_ok_and_centres_within_a_tenth_of_a_pixel(lab_session):
    frames, poses = detect_session(load_session(lab_session))
    assert (frames["status"] == "ok").all()
    assert (poses["status"] == "ok").all() and (poses["good_frames"] == 10).all()
    accuracy = summary(dot_errors_px(frames, read_truth_dots(lab_session)))
    assert accuracy["median_px"] <= 0.1 and accuracy["wrong_dot_rate"] == 0
    truth = read_truth_dots(lab_session).loc[frames["frame"]]
    centre_error = np.hypot(
        frames["uc"].to_numpy() - truth["uc"].to_numpy(), frames["vc"].to_numpy() - truth["vc"].to_numpy()
    )
    mean_error = np.hypot(
        frames["uc_mean"].to_numpy() - truth["uc"].to_numpy(), frames["vc_mean"].to_numpy() - truth["vc"].to_numpy()
    )
    assert np.median(centre_error) < 0.05 and np.median(centre_error) < np.median(mean_error)


@pytest.mark.parametrize("seed", [31, pytest.param(32, marks=pytest.mark.slow)])
def test_clutter_glare_and_occlusion_never_accept_a_dot_a_pixel_off(make_session, seed):
    folder = make_session("lab", seed, stray_objects=8, glare=True, occluded_frames=0.3, **SMALL)
    frames, _ = detect_session(load_session(folder), every_frame=True)
    assert set(frames["status"]) <= REASONS | {"ok"}
    errors = dot_errors_px(frames, read_truth_dots(folder))
    assert len(errors) == 0 or errors["error_px"].max() < 1.0


def test_a_missing_dot_rejects_every_frame_with_a_reason(make_session):
    frames, poses = detect_session(load_session(make_session("lab", 33, missing_dot=2, stray_objects=4, **SMALL)))
    assert not (frames["status"] == "ok").any()
    assert set(frames["status"]) <= {"missing_green", "not_a_square", "not_needed"}
    assert (poses["status"] == "given_up").all()


@pytest.mark.parametrize("seed", [34, 35])
def test_poses_with_the_plate_upside_down_are_found_with_the_robot(make_session, seed):
    """Footnote 6 / §4.2: the simulator turns the plate half a turn at two poses (red where dot 3 belongs)."""
    folder = make_session("lab", seed, upside_down_poses=2, **SMALL)
    frames, poses = detect_session(load_session(folder))
    turned = {pose for pose, truth in load_truth(folder).poses.items() if truth.upside_down}
    assert len(turned) == 2
    assert set(frames.loc[frames["status"] == "upside_down", "pose"]) == turned
    assert set(poses.loc[poses["status"] == "given_up", "pose"]) == turned
    assert (frames.loc[~frames["pose"].isin(turned), "status"] == "ok").all()
