"""kuka2_eyeinhand (real, ../shared/real; issue 13 "Must show"): all 28 views of the 17 x 24-corner
chessboard detected with one numbering tied to the board, and intrinsics from them at RMS <= 0.1 px."""

import cv2
import numpy as np
import pytest

from fixtures.real import kuka2_session, real_dataset
from spotcal.detect.boards import CHESSBOARD_SEARCHES, find_board, read_grey
from spotcal.detect.numbering import colour_agreement, fix_view
from spotcal.detect.stage import detect
from spotcal.intrinsics.stage import estimate_intrinsics
from spotcal.paths import rule_files
from spotcal.session.load import load_session

SOURCE = real_dataset("kuka2_eyeinhand")
pytestmark = [
    pytest.mark.skipif(SOURCE is None, reason="../shared/real/kuka2_eyeinhand is absent (real data, not in the repo)"),
    pytest.mark.slow,  # 28 real views detected: about 40 s
]


@pytest.fixture(scope="module")
def kuka2(tmp_path_factory):
    folder = kuka2_session(SOURCE, tmp_path_factory.mktemp("real") / "kuka2")
    results = folder.parent / "results"
    frames, points = detect(**rule_files("detect", folder, results))
    camera = estimate_intrinsics(**rule_files("intrinsics", folder, results))
    return folder, frames, points, camera


def test_all_28_views_are_detected_with_every_corner(kuka2):
    _, frames, points, _ = kuka2
    assert len(frames) == 28 and (frames["status"] == "ok").all(), frames[frames["status"] != "ok"]
    assert (points.groupby("frame").size() == 17 * 24).all()


def test_point_zero_is_at_the_white_corner_in_every_view(kuka2):
    """SOURCE.md: only the colours tell the ends apart; each view's numbering agrees with them (and,
    every view being ok, with the robot motion: spotcal.detect.numbering)."""
    folder, frames, points, _ = kuka2
    for frame, name in zip(frames["frame"], frames["file"]):
        grey = read_grey(folder / name)
        view = points[points["frame"] == frame][["u", "v"]].to_numpy()
        assert colour_agreement(grey, (17, 24), view) > 0.95


def test_the_intrinsics_fit_to_a_tenth_of_a_pixel(kuka2):
    *_, camera = kuka2
    assert camera["source"] == "estimated" and camera["views"] == 28
    assert camera["rms_px"] <= 0.1
    assert camera["sigma"]["fx"] < 0.5 and camera["sigma"]["fy"] < 0.5


@pytest.mark.parametrize("frame", [0, 13, 27])
def test_a_view_turned_half_a_turn_numbers_the_same_physical_corners(kuka2, frame):
    folder, _, points, _ = kuka2
    session = load_session(folder)
    grey = read_grey(folder / f"frames/frame_{frame + 1:02d}.png")
    turned = cv2.rotate(grey, cv2.ROTATE_180)
    view = find_board(turned, session.target)
    status, _, pixels = fix_view(session.target, turned, view.pixels_px)
    height, width = grey.shape
    expected = [width - 1, height - 1] - points[points["frame"] == frame][["u", "v"]].to_numpy()
    # the same corners to the detector's sub-pixel repeatability (without CALIB_CB_ACCURACY up to 0.4 px,
    # frame 0; 0.19 px with it); another numbering would be >= 25 px off
    assert status == "ok" and np.abs(pixels - expected).max() < 0.5


@pytest.mark.parametrize("frame", [0, 10, 20])
def test_a_small_blurred_view_the_thorough_search_misses_is_found_by_the_search_after_it(tmp_path, frame):
    """docs/detection.md, "Chessboard flags": shrunk to a quarter and blurred (σ 2 px), these views
    defeat CALIB_CB_EXHAUSTIVE alone; the search tried next, with CALIB_CB_ACCURACY, finds every corner."""
    target = load_session(kuka2_session(SOURCE, tmp_path / "kuka2")).target
    grey = read_grey(SOURCE / f"frame_{frame + 1:02d}.png")
    small = cv2.GaussianBlur(cv2.resize(grey, None, fx=0.25, fy=0.25, interpolation=cv2.INTER_AREA), (0, 0), 2.0)
    first, *_ = CHESSBOARD_SEARCHES
    assert not cv2.findChessboardCornersSB(small, target.pattern, flags=first)[0]
    view = find_board(small, target)
    assert view.status == "ok" and view.count == 17 * 24
