"""The twin's board sessions (issue 13 item 6): spotcal-session/2 folders whose truth agrees with
itself and with the pixels, in both setups; the four-dot scenarios untouched."""

import filecmp

import cv2
import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from spotcal.core.camera import Camera, project_px
from spotcal.core.transforms import Transform
from spotcal.detect.points import detect_points_of
from spotcal.session.load import load_session
from spotcal.session.targets import charuco_board, charuco_origin_in_board_m
from spotcal.session.truth import load_target_truth
from spotcal.sim import scene, simulate_session
from spotcal.sim.arm import lab_robot
from spotcal.sim.board_render import _box, _levels, draw_board, paper
from spotcal.sim.boards import E2H_SPREADS, _in_view, board_camera, board_scenario, board_target, facing_deg
from spotcal.sim.options import POSE_SPREADS, Options

SMALL = {"poses": 8}


@pytest.mark.parametrize("name", ["chessboard", "charuco", "circles"])
def test_drawing_only_the_pixels_an_edge_crosses_sub_sampled_gives_the_fully_sub_sampled_image(name):
    camera = Camera()
    target = board_target(name, Transform.identity("target", "effector"))
    rotation = Rotation.from_euler("zx", [37, 20], degrees=True).as_matrix()  # facing the camera, turned
    centre = target.points_m.mean(axis=0)
    in_camera = Transform.from_rotation_translation(rotation, [0.0, 0.0, 0.7] - rotation @ centre, "target", "camera")
    fast = np.zeros((camera.height, camera.width, 3), np.float32)
    draw_board(fast, camera, target, in_camera, 4, 1.0)
    u0, v0, u1, v1 = box = _box(camera, target, in_camera)
    levels = _levels(target, in_camera, scene.supersample_rays(camera, box, 4))
    full = scene.block_mean(np.nan_to_num(levels).astype(np.float32), 4)
    assert np.abs(fast[v0:v1, u0:u1, 0] - full).max() < 1e-3
    assert full.max() > 200 and np.count_nonzero(full) > 5000


@pytest.mark.parametrize("setup", ["eye_to_hand", "eye_in_hand"])
def test_the_truth_agrees_with_itself_and_the_session(make_session, setup):
    folder = make_session("chessboard", 31, setup=setup, **SMALL)
    session, truth = load_session(folder), load_target_truth(folder)
    assert (session.format, session.setup, session.target.type) == ("spotcal-session/2", setup, "chessboard")
    assert session.camera == truth.camera and len(session.frames) == 8 and session.robot.urdf == "irp6p"
    for frame, pose in zip(session.frames["frame"], session.frames["pose"]):
        true = truth.poses[pose]
        if setup == "eye_to_hand":
            seen = truth.rig.inverse() @ true.effector_in_base @ truth.mount
        else:
            seen = (true.effector_in_base @ truth.rig).inverse() @ truth.mount
        assert max(seen.distance_to(true.target_in_camera)) < 1e-9
        pixels = truth.points[truth.points["frame"] == frame][["u", "v"]].to_numpy()
        np.testing.assert_allclose(
            pixels, project_px(truth.camera, true.target_in_camera.apply(session.target.points_m)), atol=1e-6
        )
    reported, actual = session.effector_in_base[0], truth.poses[0].effector_in_base
    assert 0 < reported.distance_to(actual)[0] < 0.002  # the robot's reading noise, as the lab's


def test_noise_free_corners_show_where_the_truth_says(make_session):
    folder = make_session("chessboard", 34, setup="eye_in_hand", poses=4, noise_sigma=0.0, lighting=False)
    _, points = detect_points_of(load_session(folder))
    truth = load_target_truth(folder).points.set_index(["frame", "point"])
    true = truth.loc[list(zip(points["frame"], points["point"])), ["u", "v"]].to_numpy()
    error = np.hypot(*(points[["u", "v"]].to_numpy() - true).T)
    assert np.median(error) < 0.05 and error.max() < 0.2


@pytest.mark.slow  # ten seconds of rendering and fitting: CI runs it
def test_eye_in_hand_charuco_views_may_show_part_of_the_board(make_session):
    folder = make_session("charuco", 31, setup="eye_in_hand", **SMALL)
    visible = load_target_truth(folder).points.groupby("frame")["visible"].sum()
    frames, points = detect_points_of(load_session(folder))
    assert visible.min() < 24 and (frames["status"] == "ok").all()
    assert points.groupby("frame").size().min() < 24


def test_board_sessions_are_deterministic_and_the_lab_records_no_board_option(tmp_path):
    a = simulate_session(tmp_path / "a", "charuco", 5, poses=2, camera_in_session=False)
    b = simulate_session(tmp_path / "b", "charuco", 5, poses=2, camera_in_session=False, threads=2)
    names = ["session.yaml", "poses.csv", "truth.yaml", "truth_points.csv", "frames/0000.png", "frames/0001.png"]
    _, mismatch, errors = filecmp.cmpfiles(a, b, names, shallow=False)
    assert mismatch == errors == []
    doc = yaml.safe_load((a / "session.yaml").read_text())
    assert "camera" not in doc and doc["simulation"]["options"]["setup"] == "eye_to_hand"
    lab = simulate_session(tmp_path / "lab", "lab", 5, poses=1, frames=1)
    assert "setup" not in yaml.safe_load((lab / "session.yaml").read_text())["simulation"]["options"]


def test_the_stated_mount_is_off_the_true_one_by_the_offset_asked_for(tmp_path):
    folder = simulate_session(
        tmp_path / "m", "chessboard", 6, poses=2, setup="eye_in_hand", plate_offset_m=0.01, plate_offset_deg=2.0
    )
    session, truth = load_session(folder), load_target_truth(folder)
    moved_m, turned_deg = session.target.mount.distance_to(truth.mount)
    assert moved_m == pytest.approx(0.01, abs=1e-9) and turned_deg == pytest.approx(2.0, abs=1e-7)
    assert not session.target.mount_known and session.target.mount.name == "target_in_base"


def test_a_charuco_print_is_opencv_s_own_board_image():
    """The print the renderer looks up (squares, marker cells, paper round each marker) is what
    OpenCV draws for the board, at every pixel of its image not beside an edge."""
    target = board_target("charuco", Transform.identity("target", "effector"))
    board = charuco_board(target.pattern, target.square_m, target.marker_m, target.dictionary)
    px_per_square = 70  # (OpenCV 5.1 refuses 60: its marker rectangle rounds off the image)
    cols, rows = target.pattern[0] + 1, target.pattern[1] + 1
    image = board.generateImage((cols * px_per_square, rows * px_per_square), None, 0, 1) > 127
    v, u = np.mgrid[0 : image.shape[0], 0 : image.shape[1]]
    origin = charuco_origin_in_board_m(board)
    metres = target.square_m / px_per_square
    drawn = paper(target, (u + 0.5) * metres - origin[0], (v + 0.5) * metres - origin[1]) == 1.0
    kernel = np.ones((5, 5), np.uint8)
    beside_an_edge = cv2.dilate(image.astype(np.uint8), kernel) != cv2.erode(image.astype(np.uint8), kernel)
    assert beside_an_edge.mean() < 0.3 and (~image).mean() > 0.3  # markers and black squares drawn
    assert np.array_equal(drawn[~beside_an_edge], image[~beside_an_edge])


@pytest.mark.parametrize("megapixels", [1, 2, 8])
def test_megapixels_scale_the_pixel_grid_of_the_same_view_and_lens(megapixels):
    camera, scaled = Camera(), board_camera(megapixels)
    assert abs(scaled.width * scaled.height / 1e6 - megapixels) < 0.05 * megapixels
    assert scaled.width % 16 == 0 and scaled.width * 3 == scaled.height * 4 and scaled.dist == camera.dist
    rays = np.array([[0.1, -0.05, 1.0], [-0.2, 0.15, 1.0]])
    scale = np.array([scaled.width / camera.width, scaled.height / camera.height])
    # pixel edges at -0.5 .. width - 0.5: a ray falls on the same place of the picture
    assert np.allclose(project_px(scaled, rays) + 0.5, (project_px(camera, rays) + 0.5) * scale)
    assert board_camera(None) == camera


def test_a_wide_spread_turns_the_shoulder_and_elbow_further_with_the_board_whole_in_view():
    """``pose_spread wide`` (what joint offsets need: docs/calibration.md, "On the twin: the arm
    models") keeps every pose reachable, within the joint limits, the whole board in view and facing
    the camera within its limit."""
    assert POSE_SPREADS == tuple(E2H_SPREADS)
    robot, joints = lab_robot(), {}
    for spread in POSE_SPREADS:
        scenario = board_scenario("charuco", Camera(), 7, Options(poses=16, pose_spread=spread))
        joints[spread] = np.stack([p.q_true_rad for p in scenario.poses])
        for pose in scenario.poses:
            assert robot.within_limits(pose.q_true_rad)
            assert _in_view(scenario.camera, scenario.target, pose.target_in_camera, partial=False)
            assert facing_deg(pose.target_in_camera) <= E2H_SPREADS[spread].max_facing_deg
    assert (joints["wide"][:, 1:3].std(axis=0) > 1.5 * joints["lab"][:, 1:3].std(axis=0)).all()
