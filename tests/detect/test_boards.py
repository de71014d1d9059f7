"""Board detection (issue 13 item 2): every detector on rendered boards numbers each point as the
physical board does, in every view (also views turned half a turn, where a chessboard's numbering
flips); symmetric grids are numbered by the robot motion; observations replace detection."""

import shutil

import cv2
import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from fixtures.boards import write_board_session
from spotcal.cli import main
from spotcal.detect import points as points_module
from spotcal.detect.boards import find_board, read_grey
from spotcal.detect.numbering import TOLERANCE_DEG, colour_agreement, consistent_across_views, fix_view
from spotcal.detect.points import detect_points_of
from spotcal.detect.stage import detect
from spotcal.paths import rule_files
from spotcal.session.load import load_session
from spotcal.session.targets import point_symmetries
from spotcal.session.truth import load_target_truth

SMALL = {"poses": 8}
TRUE_PX = (
    1.0  # a detected point this near its true pixel is that point: the pitch is > 20 px, a wrong number >= 1 pitch off
)


def errors_px(folder, points: pd.DataFrame, turn=None) -> np.ndarray:
    """Distance of each detected point from the true pixel of the point of its number (or of the
    number ``turn`` maps it to: a symmetric grid's numbering is fixed only up to a half turn)."""
    truth = load_target_truth(folder).points.set_index(["frame", "point"])
    ids = points["point"].to_numpy() if turn is None else turn[points["point"].to_numpy()]
    true = truth.loc[list(zip(points["frame"], ids)), ["u", "v"]].to_numpy()
    return np.hypot(*(points[["u", "v"]].to_numpy() - true).T)


def turn_in_image_deg(folder, frames) -> np.ndarray:
    """How far the board's first row is turned in the image from pointing right, per frame (degrees)."""
    truth = load_target_truth(folder).points
    first = truth[truth["point"] == 0].set_index("frame").loc[frames, ["u", "v"]].to_numpy()
    second = truth[truth["point"] == 1].set_index("frame").loc[frames, ["u", "v"]].to_numpy()
    return np.degrees(np.arctan2(*(second - first)[:, ::-1].T))


# the ChArUco and the eye-in-hand views render for seconds each: CI runs them
@pytest.mark.parametrize("name", ["chessboard", pytest.param("charuco", marks=pytest.mark.slow), "asymmetric_circles"])
@pytest.mark.parametrize("setup", ["eye_to_hand", pytest.param("eye_in_hand", marks=pytest.mark.slow)])
def test_every_point_has_its_physical_number_in_every_view(make_session, name, setup):
    folder = make_session(name, 31, setup=setup, **SMALL)
    frames, points = detect_points_of(load_session(folder))
    assert (frames["status"] == "ok").sum() >= 7, frames[["frame", "status", "message"]]
    assert errors_px(folder, points).max() < TRUE_PX
    assert (points.groupby("frame").size() >= 4).all()
    if setup == "eye_in_hand":  # the camera turns freely about its axis
        assert np.abs(turn_in_image_deg(folder, frames["frame"])).max() > 150


def test_a_half_turn_symmetric_grid_is_numbered_alike_in_every_view_by_the_robot(make_session):
    folder = make_session("circles", 32, setup="eye_in_hand", **SMALL)
    session = load_session(folder)
    frames, points = detect_points_of(session)
    assert (frames["status"] == "ok").all() and not session.target.mount_known
    half = point_symmetries(session.target.points_m)["half_turn"]
    straight, turned = errors_px(folder, points), errors_px(folder, points, half)
    assert min(straight.max(), turned.max()) < TRUE_PX  # the same end is point 0 in every view
    assert np.abs(turn_in_image_deg(folder, frames["frame"])).max() > 150


def test_a_chessboard_numbered_from_the_wrong_end_or_mirrored_is_put_right(make_session):
    folder = make_session("chessboard", 31, setup="eye_in_hand", **SMALL)
    session = load_session(folder)
    grey = read_grey(folder / "frames/0000.png")
    view = find_board(grey, session.target)
    _, _, right = fix_view(session.target, grey, view.pixels_px)
    turns = point_symmetries(session.target.points_m)
    for wrong in (right[turns["half_turn"]], right[turns["mirror_x"]], right[turns["mirror_y"]]):
        status, _, fixed = fix_view(session.target, grey, wrong)
        assert status == "ok" and np.array_equal(fixed, right)
    assert colour_agreement(grey, session.target.pattern, right) > 0.95
    assert colour_agreement(grey, session.target.pattern, right[turns["half_turn"]]) < 0.05


def test_a_view_whose_colours_do_not_tell_the_ends_apart_is_refused(make_session):
    folder = make_session("chessboard", 31, setup="eye_in_hand", **SMALL)
    session = load_session(folder)
    grey = read_grey(folder / "frames/0000.png")
    view = find_board(grey, session.target)
    flat = np.full_like(grey, 128)
    status, message, _ = fix_view(session.target, flat, view.pixels_px)
    assert status == "ambiguous_numbering" and "which end" in message


def _spread_rotations(n, seed, spread_deg=30):
    """Rotations up to about ``spread_deg`` apart per axis around one, as a session's arm poses are."""
    rng = np.random.default_rng(seed)
    nominal = Rotation.random(random_state=seed)
    return (nominal * Rotation.from_rotvec(np.radians(rng.uniform(-spread_deg, spread_deg, (n, 3))))).as_matrix()


def test_views_are_checked_against_the_robot_and_symmetric_ones_turned():
    """A view numbered half a turn off disagrees with the robot; where the grid allows it, it is turned back."""
    effector = _spread_rotations(12, 1)
    mount = Rotation.random(random_state=2).as_matrix()
    board = np.array([e.T @ mount for e in effector])  # eye-in-hand, camera on the flange: R_i = E_iᵀ Z
    turn = np.diag([-1.0, -1, 1])
    numbered = board.copy()
    numbered[[2, 5, 7]] = numbered[[2, 5, 7]] @ turn
    turns, mismatch = consistent_across_views(numbered, effector, may_turn=True)
    assert sorted(np.flatnonzero(turns)) == [2, 5, 7] and mismatch.max() < 1e-6
    turns, mismatch = consistent_across_views(numbered, effector, may_turn=False)
    assert not turns.any() and sorted(np.flatnonzero(mismatch > TOLERANCE_DEG)) == [2, 5, 7]


def test_the_numbering_check_of_a_large_session_takes_its_camera_from_a_spread_of_views(make_session, monkeypatch):
    """Without a stated camera, more views than CHECK_CAMERA_VIEWS: the camera from that many, each
    view's pose by PnP; the same statuses and points (a half turn is >= 142 deg off, the cut costs far less)."""
    folder = make_session("circles", 32, setup="eye_in_hand", camera_in_session=False, **SMALL)
    frames, points = detect_points_of(load_session(folder))
    monkeypatch.setattr(points_module, "CHECK_CAMERA_VIEWS", 4)
    spread_frames, spread_points = detect_points_of(load_session(folder))
    assert (frames["status"] == "ok").all()
    pd.testing.assert_frame_equal(spread_frames, frames)
    pd.testing.assert_frame_equal(spread_points, points)


def test_a_wrongly_numbered_view_is_refused_in_frames_csv(make_session, tmp_path):
    """A view turned in the image (as if the robot said the camera had not turned) is inconsistent."""
    source = make_session("chessboard", 31, setup="eye_in_hand", **SMALL)
    folder = tmp_path / "turned"
    shutil.copytree(source, folder)
    image = cv2.imread(str(folder / "frames/0003.png"), cv2.IMREAD_UNCHANGED)
    cv2.imwrite(str(folder / "frames/0003.png"), cv2.rotate(image, cv2.ROTATE_180))
    frames, points = detect(**rule_files("detect", folder, tmp_path / "results"))
    assert frames.set_index("frame").loc[3, "status"] == "inconsistent_numbering"
    assert (frames.drop(index=3)["status"] == "ok").all() and 3 not in set(points["frame"])


def test_grey_colour_and_16_bit_frames_give_the_same_points(make_session, tmp_path):
    source = make_session("charuco", 33, setup="eye_to_hand", poses=4)
    frames, points = detect_points_of(load_session(source))
    for kind in ("colour", "16-bit"):
        folder = tmp_path / kind
        shutil.copytree(source, folder)
        for path in sorted((folder / "frames").glob("*.png")):
            grey = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
            image = cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR) if kind == "colour" else grey.astype(np.uint16) * 257
            cv2.imwrite(str(path), image)
        again_frames, again = detect_points_of(load_session(folder))
        assert list(again_frames["status"]) == list(frames["status"])
        np.testing.assert_allclose(again[["u", "v"]], points[["u", "v"]], atol=0.02)


def test_observations_give_frames_and_points_without_reading_an_image(tmp_path):
    folder = write_board_session(
        tmp_path / "obs", "chessboard", observations="observations.csv", frames=3, camera={"width": 640, "height": 480}
    )
    pd.DataFrame(
        {
            "frame": [2, 0, 0, 2, 2, 2, 0, 0],
            "point": [7, 3, 1, 8, 9, 10, 5, 6],
            "u": [1.0, 2.0, 3.0, 4, 5, 6, 7, 8],
            "v": [4.0, 5.0, 6.0, 7, 8, 9, 10, 11],
            "x": [0.1, None, 0.3, 0.1, 0.1, 0.1, 0.1, 0.1],
            "y": [0.1, None, 0.3, 0.1, 0.1, 0.1, 0.1, 0.1],
            "z": [1.0, None, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
        }
    ).to_csv(folder / "observations.csv", index=False)
    frames, points = detect(**rule_files("detect", folder, tmp_path / "results"))
    assert list(frames["status"]) == ["ok", "no_points", "ok"] and list(frames["points"]) == [4, 0, 4]
    assert points[["frame", "point"]].values.tolist() == [
        [0, 1],
        [0, 3],
        [0, 5],
        [0, 6],
        [2, 7],
        [2, 8],
        [2, 9],
        [2, 10],
    ]
    assert list(points.columns) == ["frame", "pose", "point", "u", "v", "x", "y", "z"]
    assert np.isnan(points.loc[1, "x"]) and points.loc[0, "u"] == 3.0
    written = pd.read_csv(tmp_path / "results" / "points.csv")
    assert len(written) == 8 and (tmp_path / "results" / "plots" / "detect_points.png").is_file()


def test_the_command_takes_a_board_session_to_its_points_as_the_workflow_does(tmp_path):
    folder = write_board_session(
        tmp_path / "obs", "chessboard", observations="observations.csv", frames=2, camera={"width": 640, "height": 480}
    )
    observed = {"frame": [0] * 4 + [1] * 4, "point": [1, 2, 3, 4] * 2, "u": np.arange(8.0), "v": np.arange(8.0)}
    pd.DataFrame(observed).to_csv(folder / "observations.csv", index=False)
    assert main(["detect", str(folder), "--results-dir", str(tmp_path / "results"), "--no-figures"]) == 0
    assert len(pd.read_csv(tmp_path / "results" / "obs" / "points.csv")) == 8


def test_a_four_dot_session_writes_its_dots_as_points_0_to_3(make_session, tmp_path):
    folder = make_session("lab", 1, poses=4, frames=2)
    frames, _ = detect(**{**rule_files("detect", folder, tmp_path), "figures": None})
    points = pd.read_csv(tmp_path / "points.csv")
    ok = frames[frames["status"] == "ok"]
    assert len(points) == 4 * len(ok) and list(points.columns) == ["frame", "pose", "point", "u", "v", "area_px"]
    dot_3 = points[points["point"] == 2].set_index("frame")
    np.testing.assert_allclose(
        dot_3.loc[ok["frame"], ["u", "v", "area_px"]].to_numpy(), ok[["u3", "v3", "size3"]].to_numpy(float)
    )
