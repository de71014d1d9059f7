"""spotcal-session/2 (issue 13 item 1): every target type loads with its numbered points and mount,
/1 sessions load unchanged as four-dot eye-to-hand, and bad /2 input names the file and row."""

import numpy as np
import pandas as pd
import pytest
import yaml

from fixtures.boards import CAMERA, TARGETS, write_board_session
from fixtures.small import write_session, write_small_session
from spotcal.core.camera import Camera
from spotcal.core.errors import SessionError
from spotcal.session.load import load_session
from spotcal.session.model import FORMAT_2

MOUNT = np.array([[1, 0, 0, 0.01], [0, 0, -1, 0.02], [0, 1, 0, 0.2], [0, 0, 0, 1.0]])


def test_a_chessboard_is_numbered_row_by_row_from_point_zero(tmp_path):
    session = load_session(write_board_session(tmp_path / "c", "chessboard", setup="eye_in_hand"))
    target = session.target
    assert (session.format, session.setup, target.type, target.pattern) == (
        FORMAT_2,
        "eye_in_hand",
        "chessboard",
        (9, 6),
    )
    assert target.points_m.shape == (54, 3) and target.planar and target.imaged and not target.colour
    np.testing.assert_allclose(
        target.points_m[[0, 1, 9, 53]], [[0, 0, 0], [0.025, 0, 0], [0, 0.025, 0], [0.2, 0.125, 0]]
    )
    assert (target.mount.child, target.mount.parent, target.mount_known, target.mount_stated) == (
        "target",
        "base",
        False,
        False,
    )


def test_charuco_points_are_opencvs_chessboard_corners_moved_to_point_zero(tmp_path):
    import cv2

    target = load_session(write_board_session(tmp_path / "h", "charuco")).target
    board = cv2.aruco.CharucoBoard((7, 5), 0.035, 0.026, cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50))
    corners = board.getChessboardCorners()
    np.testing.assert_allclose(target.points_m, corners - corners[0], atol=1e-7)
    assert target.dictionary == "DICT_4X4_50" and target.marker_m == 0.026 and not target.legacy


def test_circle_grids_follow_opencvs_layouts(tmp_path):
    symmetric = load_session(write_board_session(tmp_path / "s", "circles")).target
    np.testing.assert_allclose(symmetric.points_m[[1, 7]], [[0.03, 0, 0], [0, 0.03, 0]])
    asymmetric = load_session(write_board_session(tmp_path / "a", "asymmetric_circles")).target
    # OpenCV's sample: (2 * col + row % 2) * spacing, row * spacing
    np.testing.assert_allclose(
        asymmetric.points_m[[0, 1, 4, 5]], [[0, 0, 0], [0.04, 0, 0], [0.02, 0.02, 0], [0.06, 0.02, 0]]
    )


def test_a_points_target_is_read_from_its_csv_in_id_order(tmp_path):
    session = load_session(write_board_session(tmp_path / "p", "points", camera=CAMERA))
    np.testing.assert_allclose(session.target.points_m[:, :2], [[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1], [0.05, 0.05]])
    assert session.target.points_file == tmp_path / "p" / "target_points.csv" and not session.target.imaged


def test_a_stated_mount_is_kept_with_its_frames(tmp_path):
    spec = {**TARGETS["chessboard"], "in_effector": MOUNT.tolist(), "mount_known": True}
    target = load_session(write_board_session(tmp_path / "m", spec)).target
    assert (target.mount.name, target.mount_known, target.mount_stated) == ("target_in_effector", True, True)
    np.testing.assert_allclose(target.mount.matrix, MOUNT)


def test_a_board_session_without_camera_gets_none_not_the_thesis_camera(tmp_path):
    session = load_session(write_board_session(tmp_path / "n", "chessboard"))
    assert session.camera is None and session.frame_size is None
    sized = load_session(write_board_session(tmp_path / "z", "chessboard", camera={"width": 800, "height": 600}))
    assert sized.camera is None and sized.frame_size == (800, 600)
    given = load_session(write_board_session(tmp_path / "g", "chessboard", camera=CAMERA))
    assert given.camera == Camera(**{**CAMERA, "dist": tuple(CAMERA["dist"])})


def test_a_version_1_session_is_the_four_dot_plate_eye_to_hand_with_the_thesis_camera_fallback(tmp_path):
    written = write_small_session(tmp_path / "v1")
    (tmp_path / "v1" / "session.yaml").write_text("format: spotcal-session/1\n")
    session = load_session(tmp_path / "v1")
    assert session.camera == Camera() and session.setup == "eye_to_hand" and session.observations is None
    assert session.target.type == "four_dots" and session.target.mount.name == "plate_in_effector"
    np.testing.assert_allclose(session.target.points_m, session.plate.dots_in_plate_m)
    assert written.target.mount_known


def test_a_version_2_four_dot_session_is_the_version_1_one(tmp_path):
    write_small_session(tmp_path / "a")
    session_1 = load_session(tmp_path / "a")
    doc = yaml.safe_load((tmp_path / "a" / "session.yaml").read_text())
    plate = doc.pop("plate")
    doc.update(
        format=FORMAT_2, target={"type": "four_dots", "side": plate["side"], "in_effector": plate["in_effector"]}
    )
    (tmp_path / "a" / "session.yaml").write_text(yaml.safe_dump(doc))
    session_2 = load_session(tmp_path / "a")
    assert session_2.format == FORMAT_2 and session_2.camera == session_1.camera
    assert session_2.detection == session_1.detection and session_2.plate.side_m == session_1.plate.side_m
    np.testing.assert_allclose(session_2.target.mount.matrix, session_1.target.mount.matrix)


@pytest.mark.parametrize("target", sorted(set(TARGETS) - {"four_dots"}))
def test_a_version_2_session_rewrites_to_the_same_settings(tmp_path, target):
    camera = CAMERA if target == "points" else {"width": 640, "height": 480}
    first = load_session(
        write_board_session(tmp_path / "a", target, camera=camera, intrinsics={"distortion": ["k1", "k2"]})
    )
    write_session(tmp_path / "a", first)
    again = load_session(tmp_path / "a")
    assert (again.target.type, again.target.pattern, again.setup, again.image_size, again.distortion) == (
        first.target.type,
        first.target.pattern,
        first.setup,
        first.image_size,
        ("k1", "k2"),
    )
    np.testing.assert_allclose(again.target.points_m, first.target.points_m)


def _observations(folder, rows) -> None:
    pd.DataFrame(rows).to_csv(folder / "observations.csv", index=False)


def test_observations_need_no_images(tmp_path):
    folder = write_board_session(
        tmp_path / "o", "chessboard", camera={"width": 640, "height": 480}, observations="observations.csv"
    )
    _observations(folder, {"frame": [0, 0, 1], "point": [0, 5, 53], "u": [1.0, 2.0, 3.0], "v": [4.0, 5.0, 6.0]})
    session = load_session(folder)
    assert session.observations == folder / "observations.csv" and (session.frames["file"] == "").all()


S, OB, T, P = "session.yaml", "observations.csv", "target_points.csv", "poses.csv"
OBS = {"frame": [0, 1, 1], "point": [0, 1, 2], "u": [1.0, 2, 3], "v": [1.0, 2, 3]}
BAD = {
    "missing-square": (
        {"target": {"type": "chessboard", "pattern": [9, 6]}},
        None,
        (S, None, "a chessboard target needs square"),
    ),
    "foreign-key": (
        {"target": {**TARGETS["chessboard"], "marker": 0.01}},
        None,
        (S, None, "target/marker: not a setting of a chessboard"),
    ),
    "wrong-mount": (
        {"target": {**TARGETS["chessboard"], "in_base": MOUNT.tolist()}},
        None,
        (S, None, "eye_to_hand target is fixed on the effector; give in_effector"),
    ),
    "known-without-mount": (
        {"target": {**TARGETS["chessboard"], "mount_known": True}},
        None,
        (S, None, "no target/in_effector states the mount"),
    ),
    "bad-mount": (
        {"target": {**TARGETS["chessboard"], "in_effector": (2 * MOUNT).tolist()}},
        None,
        (S, None, "target/in_effector"),
    ),
    "big-marker": ({"target": {**TARGETS["charuco"], "marker": 0.04}}, None, (S, None, "not smaller than the square")),
    "dictionary": (
        {"target": {**TARGETS["charuco"], "dictionary": "DICT_9X9_1"}},
        None,
        (S, None, "unknown 'DICT_9X9_1'"),
    ),
    "small-dictionary": (
        {"target": {**TARGETS["charuco"], "pattern": [12, 9]}},
        None,
        (S, None, "need 65 markers, DICT_4X4_50 has fewer"),
    ),
    "square-grid": (
        {"target": {"type": "chessboard", "pattern": [7, 7], "square": 0.02}},
        None,
        (S, None, "quarter turn"),
    ),
    "symmetric-known": (
        {
            "target": {
                "type": "circles",
                "pattern": [7, 5],
                "spacing": 0.03,
                "in_effector": MOUNT.tolist(),
                "mount_known": True,
            }
        },
        None,
        (S, None, "cannot be known"),
    ),
    "symmetric-chessboard-known": (
        {
            "target": {
                "type": "chessboard",
                "pattern": [8, 6],
                "square": 0.02,
                "in_effector": MOUNT.tolist(),
                "mount_known": True,
            }
        },
        None,
        (S, None, "looks the same turned half a turn"),
    ),
    "partial-camera": (
        {"camera": {"width": 640, "height": 480, "fx": 500.0}},
        None,
        (S, None, "camera: missing fy, cx, cy, dist"),
    ),
    "four-dots-no-camera": ({"target": {"type": "four_dots"}}, None, (S, None, "camera: missing fx, fy, cx, cy, dist")),
    "points-no-camera": ({"target": {"type": "points", "points": T}}, "nonplanar", (S, None, "camera: missing")),
    "static-board": ({"kind": "static"}, None, (S, None, "kind: static sessions are the four-dot plate's")),
    "detection-board": (
        {"detection": {"min_size": 3}},
        None,
        (S, None, "detection: settings of the four-dot detector"),
    ),
    "eye-in-hand-dots": (
        {"setup": "eye_in_hand", "target": {"type": "four_dots"}, "camera": CAMERA},
        None,
        (S, None, "eye_to_hand only"),
    ),
    "tangential-alone": (
        {"intrinsics": {"distortion": ["k1", "p1"]}},
        None,
        (S, None, "p1 and p2 are estimated together"),
    ),
    "plate-in-2": ({"plate": {"side": 0.07}}, None, (S, None, "plate: in spotcal-session/2")),
    "points-bad-number": (
        {"target": {"type": "points", "points": T}, "camera": CAMERA},
        "badnumber",
        (T, 3, "column 'x' is 'abc', not a finite number"),
    ),
    "points-duplicate": (
        {"target": {"type": "points", "points": T}, "camera": CAMERA},
        "duplicate",
        (T, 2, "ids must be 0..4, each once"),
    ),
    "points-two": (  # one point is a one-point target (calibrate.one_point); two or three are no target
        {"target": {"type": "points", "points": T}, "camera": CAMERA},
        "twopoints",
        (T, None, "2 points; a target needs one .seen by a 3-D camera. or at least 4"),
    ),
    "points-outside": (
        {"target": {"type": "points", "points": "../x.csv"}, "camera": CAMERA},
        None,
        (S, None, "target/points: '../x.csv': is a file outside the session folder"),
    ),
    "obs-missing": ({"observations": OB}, None, (S, None, "observations: 'observations.csv': file not found$")),
    "obs-frame": ({"observations": OB}, {**OBS, "frame": [0, 9, 1]}, (OB, 2, "frame 9 is not in poses.csv")),
    "obs-point": ({"observations": OB}, {**OBS, "point": [0, 54, 2]}, (OB, 2, "point 54: the target's points are 0..")),
    "obs-twice": ({"observations": OB}, {**OBS, "point": [0, 1, 1]}, (OB, 3, "point 1 of frame 1 is given twice")),
    "obs-nan": ({"observations": OB}, {**OBS, "u": [1.0, "nan", 3]}, (OB, 2, "column 'u' is .*not a finite number")),
    "obs-fraction": (
        {"observations": OB},
        {**OBS, "point": [0, 1.5, 2]},
        (OB, 2, "column 'point' must be a whole number"),
    ),
    "obs-xyz-partial-row": (
        {"observations": OB},
        {**OBS, "x": [0.1, 0.2, 0.3], "y": [0.1, None, 0.3], "z": [1, 1, 1]},
        (OB, 2, "x, y, z must be all given or all empty"),
    ),
    "obs-xy-only": (
        {"observations": OB},
        {**OBS, "x": [0.1, 0.2, 0.3], "y": [0.1, 0.2, 0.3]},
        (OB, None, "columns x, y without the rest of x, y, z"),
    ),
    "obs-no-size": ({"observations": OB, "camera": None}, OBS, (S, None, "no frame has an image to take the size")),
    "blank-file-without-observations": ({}, "blankfile", (P, 2, "empty 'file'")),
}


def _break(folder, files):
    if files == "nonplanar":
        pd.DataFrame(
            {"point": range(5), "x": [0, 0.1, 0, 0.1, 0.05], "y": [0, 0, 0.1, 0.1, 0.05], "z": [0, 0, 0, 0, 0.03]}
        ).to_csv(folder / T, index=False)
    elif files == "badnumber":
        table = pd.read_csv(folder / T).astype({"x": object})
        table.loc[2, "x"] = "abc"
        table.to_csv(folder / T, index=False)
    elif files == "duplicate":
        table = pd.read_csv(folder / T)
        table.loc[1, "point"] = 2
        table.to_csv(folder / T, index=False)
    elif files == "twopoints":
        pd.read_csv(folder / T).sort_values("point").head(2).to_csv(folder / T, index=False)
    elif files == "blankfile":
        table = pd.read_csv(folder / P)
        table.loc[1, "file"] = ""
        table.to_csv(folder / P, index=False)
    elif isinstance(files, dict):
        _observations(folder, files)


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_version_2_input_names_file_and_row(tmp_path, case):
    settings, files, (name, row, message) = BAD[case]
    settings = dict(settings)
    target = settings.pop("target", "chessboard")
    camera = settings.pop("camera", {"width": 640, "height": 480})
    folder = write_board_session(tmp_path / "s", target, camera=camera, **settings)
    _break(folder, files)
    with pytest.raises(SessionError, match=message) as caught:
        load_session(folder)
    assert (caught.value.path.name, caught.value.row) == (name, row)


def test_a_version_1_file_with_version_2_keys_is_refused(tmp_path):
    write_small_session(tmp_path / "k")
    path = tmp_path / "k" / "session.yaml"
    path.write_text(path.read_text() + "setup: eye_in_hand\n")
    with pytest.raises(SessionError, match="setup: only in 'format: spotcal-session/2'"):
        load_session(tmp_path / "k")
