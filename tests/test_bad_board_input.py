"""Board and points sessions fail by name (issue 29, item 5): the cause that explains the most,
at the user's file and row, before its consequences (every view inconsistent, too few views, a
ZeroDivisionError or OpenCV assertion). The rendered cases are rows of tests/test_bad_sessions.py."""

import pandas as pd
import pytest

from fixtures.boards import CAMERA, write_board_session
from spotcal.core.errors import SessionError
from spotcal.detect.checks import check_pose_table, require_target_found
from spotcal.detect.points import detect_points_of
from spotcal.session.load import load_session


def board(tmp_path, camera=CAMERA):
    return write_board_session(tmp_path / "board", "chessboard", camera=camera)


def test_an_image_named_at_two_poses_is_refused_at_its_row(tmp_path):
    folder = board(tmp_path)
    table = pd.read_csv(folder / "poses.csv")
    table["file"] = "frames/0000.png"
    table.to_csv(folder / "poses.csv", index=False)
    with pytest.raises(SessionError, match=r"'frames/0000.png' is named at pose 0 \(row 1\) and at pose 1") as caught:
        check_pose_table(load_session(folder))
    assert caught.value.row == 2


def test_one_pose_id_with_different_readings_is_refused_at_its_row(tmp_path):
    folder = board(tmp_path)
    table = pd.read_csv(folder / "poses.csv")
    table["pose"] = 0
    table.to_csv(folder / "poses.csv", index=False)
    with pytest.raises(SessionError, match=r"row 2 gives pose 0 another arm reading than row 1") as caught:
        check_pose_table(load_session(folder))
    assert caught.value.row == 2


def test_a_focal_length_in_millimetres_is_refused(tmp_path):
    with pytest.raises(SessionError, match=r"camera: fx 4.8 is less than any lens .* not millimetres"):
        load_session(board(tmp_path, camera={**CAMERA, "fx": 4.8}))
    load_session(write_board_session(tmp_path / "wide", "chessboard", camera={**CAMERA, "fx": 60.0, "fy": 60.0}))


def frames_csv(tmp_path, statuses, message):
    path = tmp_path / "frames.csv"
    rows = [
        {"frame": i, "pose": i, "file": f"frames/{i:04d}.png", "status": s, "points": 0, "message": message}
        for i, s in enumerate(statuses)
    ]
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


def test_a_target_found_in_no_frame_names_the_target_block_with_the_detectors_words(tmp_path):
    session = load_session(board(tmp_path))
    path = frames_csv(tmp_path, ["not_found"] * 4, "0 ChArUco corners from 0 DICT_5X5_100 markers; need 4")
    with pytest.raises(
        SessionError, match=r"session.yaml: target: the chessboard .* 0 ChArUco corners from 0 DICT_5X5_100"
    ) as caught:
        require_target_found(session, path, 3)
    assert caught.value.path.name == "session.yaml"
    require_target_found(session, frames_csv(tmp_path, ["ok", "ok", "ok", "not_found"], ""), 3)


def test_too_few_poses_are_the_pose_tables_fault(tmp_path):
    session = load_session(board(tmp_path))
    path = frames_csv(tmp_path, ["ok", "ok"], "")
    with pytest.raises(SessionError, match=r"only 2 arm pose\(s\) \(2 frames\); the calibration needs at least 3"):
        require_target_found(session, path, 3)


def test_an_observed_frame_of_three_points_is_left_out_by_name(tmp_path):
    folder = write_board_session(tmp_path / "points", "points", camera=CAMERA, observations="observations.csv")
    observed = {"frame": [0] * 3 + [1] * 5, "point": [0, 1, 2, 0, 1, 2, 3, 4], "u": 100.0, "v": 50.0}
    observed["u"] = [100.0 + 10 * k for k in range(8)]
    pd.DataFrame(observed).to_csv(folder / "observations.csv", index=False)
    frames, points = detect_points_of(load_session(folder))
    assert frames["status"].tolist()[:2] == ["too_few_points", "ok"]
    assert set(points["frame"]) == {1}
