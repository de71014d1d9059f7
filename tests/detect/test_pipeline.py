"""Session-level detection: the §4.2 per-pose rule, frames.csv / detection_poses.csv, upside-down poses."""

import cv2
import numpy as np
import pandas as pd
import pytest
import yaml
from scipy.spatial.transform import Rotation

from fixtures.drawing import CAMERA, FACING, GREEN, PLATE, draw
from spotcal.core.transforms import Transform
from spotcal.detect import pipeline
from spotcal.detect.pipeline import FRAME_COLUMNS, POSE_COLUMNS, detect_session
from spotcal.detect.plots import plot_status
from spotcal.detect.stage import detect
from spotcal.paths import rule_files
from spotcal.session.load import load_session
from spotcal.session.model import Detection

CAMERA_IN_BASE = Transform.from_rvec_tvec([np.pi, 0, 0], [0.77, 0.0, 1.19], "camera", "base")


def plate_in_camera(pose: int) -> Transform:
    """Facing poses whose x axis turns from pose to pose, as an operator's would."""
    spin = Rotation.from_rotvec([0.15 * np.sin(pose), 0.1 * np.cos(pose), 0.7 * pose])
    rotation = Rotation.from_rotvec(FACING) * spin
    return Transform.from_rotation_translation(rotation.as_matrix(), [0.03 * pose - 0.05, 0.02, 1.0], "plate", "camera")


def dots_px(pose: Transform) -> np.ndarray:
    rvec = Rotation.from_matrix(pose.rotation).as_rotvec()
    px, _ = cv2.projectPoints(PLATE.dots_in_plate_m, rvec, pose.translation_m, CAMERA.matrix, CAMERA.dist_coeffs)
    return px.reshape(-1, 2)


TURNED_OVER = Transform.from_rvec_tvec([0, np.pi, 0], [0, 0, 0], "plate", "plate")  # about plate y


def write_session(folder, kinds: dict[int, list[str]], capture=None):
    """Frames per pose: 'ok' (clean plate), 'bad' (no red dot), 'corrupt' (not a PNG), 'flipped' (turned
    over), 'cut' (a JPEG truncated half way), 'small' (640x480)."""
    (folder / "frames").mkdir(parents=True)
    rows, frame = [], 0
    for pose, kinds_of_pose in kinds.items():
        true_pose = plate_in_camera(pose)
        effector = CAMERA_IN_BASE @ true_pose @ PLATE.in_effector.inverse()
        for kind in kinds_of_pose:
            name = f"frames/{frame:04d}." + ("jpg" if kind == "cut" else "png")
            shown = true_pose @ TURNED_OVER if kind == "flipped" else true_pose
            image = draw(dots_px(shown)[1:], colours=(GREEN,) * 3) if kind == "bad" else draw(dots_px(shown))
            if kind == "corrupt":
                (folder / name).write_bytes(b"\x89PNG not really")
            elif kind == "cut":
                data = cv2.imencode(".jpg", image)[1].tobytes()
                (folder / name).write_bytes(data[: len(data) // 2])
            elif kind == "small":
                cv2.imwrite(str(folder / name), image[:480, :640])
            else:
                cv2.imwrite(str(folder / name), image)
            rows.append([frame, pose, name, *effector.translation_m, *effector.quat_xyzw])
            frame += 1
    pd.DataFrame(rows, columns=["frame", "pose", "file", "x", "y", "z", "qx", "qy", "qz", "qw"]).to_csv(
        folder / "poses.csv", index=False
    )
    doc = {"format": "spotcal-session/1", "kind": "calibration", "capture": capture or {"pic_count": 2, "max_pic": 3}}
    (folder / "session.yaml").write_text(yaml.safe_dump(doc))
    return folder


@pytest.fixture(scope="module")
def rule_session(tmp_path_factory):
    kinds = {0: ["ok"] * 4, 1: ["bad", "bad", "bad", "ok"], 2: ["ok", "corrupt", "ok"], 3: ["ok", "bad"]}
    return write_session(tmp_path_factory.mktemp("rule"), kinds)


def test_per_pose_rule_of_section_4_2(rule_session):
    frames, poses = detect_session(load_session(rule_session))
    assert list(frames.columns) == FRAME_COLUMNS and list(poses.columns) == POSE_COLUMNS
    assert frames["status"].tolist() == [
        "ok",
        "ok",
        "not_needed",
        "not_needed",  # pic_count 2 reached
        "missing_red",
        "missing_red",
        "missing_red",
        "not_needed",  # max_pic 3 tried: given up
        "ok",
        "unreadable",
        "ok",
        "ok",
        "missing_red",  # frames ran out: keeps its one good frame
    ]
    assert poses["status"].tolist() == ["ok", "given_up", "ok", "ok"]
    assert poses["good_frames"].tolist() == [2, 0, 2, 1] and poses["tried_frames"].tolist() == [2, 3, 3, 2]
    assert "missing_red 3" in poses["reason"][1] and "only 1 good" in poses["reason"][3]
    assert frames.loc[frames["status"] != "ok", "u1"].isna().all()
    assert frames.loc[frames["status"] == "ok", ["u1", "vc", "size4"]].notna().all().all()


@pytest.mark.parametrize("threads", [2, 5])
def test_threads_examine_the_frames_the_rule_looks_at_and_no_other(rule_session, monkeypatch, threads):
    """Decoding ahead on threads gives the frames.csv of one thread, and a not_needed frame is never read."""
    one, _ = detect_session(load_session(rule_session))
    examined = []
    examine = pipeline.examine
    monkeypatch.setattr(pipeline, "examine", lambda path, session: examined.append(path) or examine(path, session))
    many, _ = detect_session(load_session(rule_session), threads=threads)
    pd.testing.assert_frame_equal(many, one)
    assert sorted(p.name for p in examined) == sorted(one.loc[one["status"] != "not_needed", "file"].str[7:])


def test_outputs_are_byte_identical_between_runs(rule_session, tmp_path):
    for run in ("a", "b"):
        detect(**{**rule_files("detect", rule_session, tmp_path / run), "figures": None})
    for name in ("frames.csv", "detection_poses.csv"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    problems = pd.read_csv(tmp_path / "a" / "problems.csv")
    assert problems["message"].str.contains("cannot be read").sum() == 1


def test_figures_and_manifest(rule_session, tmp_path):
    detect(**rule_files("detect", rule_session, tmp_path))
    manifest = yaml.safe_load((tmp_path / "detect_figures.json").read_text())
    assert [m["file"] for m in manifest] == [
        "plots/detect_steps.png",
        "plots/detect_steps_rejected.png",
        "plots/detect_status.png",
    ]
    assert all((tmp_path / m["file"]).stat().st_size > 10_000 for m in manifest)


@pytest.mark.parametrize("flipped", [{2}, {0, 1, 2, 3, 4}])
def test_poses_with_the_plate_turned_over_are_upside_down(tmp_path, flipped):
    """Footnote 6 of §2.1.2: numbering needs the plate's z axis towards the camera; turned over about
    its y axis the red dot is where the arm pose puts dot 3 (one pose, or the whole session)."""
    kinds = {pose: ["flipped" if pose in flipped else "ok"] * 2 for pose in range(5)}
    frames, poses = detect_session(load_session(write_session(tmp_path, kinds)))
    assert set(frames.loc[frames["pose"].isin(flipped), "status"]) == {"upside_down"}
    assert set(frames.loc[~frames["pose"].isin(flipped), "status"]) <= {"ok"}
    poses = poses.set_index("pose")
    assert set(poses.loc[list(flipped), "status"]) == {"given_up"}
    assert poses.loc[list(flipped), "reason"].str.contains("upside down").all()


def test_turned_over_about_x_puts_every_dot_where_the_mounted_plate_has_it():
    """Why no status can flag it: the greens trade places, the image and the numbered dots are the same."""
    from spotcal.detect.frame import detect_frame

    mounted = plate_in_camera(1)
    about_x = mounted @ Transform.from_rvec_tvec([np.pi, 0, 0], [0, 0, 0], "plate", "plate")
    result = detect_frame(draw(dots_px(about_x)), Detection(), CAMERA, PLATE)
    assert result.status == "ok"
    np.testing.assert_allclose(result.dots_px, dots_px(mounted), atol=0.05)


def test_truncated_jpeg_and_wrong_size_frames_are_named(tmp_path):
    session = load_session(write_session(tmp_path, {0: ["ok", "cut", "small", "ok"]}, {"pic_count": 2, "max_pic": 4}))
    frames, _ = detect_session(session)
    assert frames["status"].tolist() == ["ok", "unreadable", "wrong_size", "ok"]


def test_the_status_figure_draws_a_session_without_an_ok_frame():
    """Issue 15: every frame rejected (a wrong fx, a plate upside down everywhere) was a KeyError."""
    frames = pd.DataFrame({"pose": [0, 0, 1], "status": ["not_a_square", "upside_down", "not_a_square"]})
    figure = plot_status(frames)
    assert [t.get_text() for t in figure.legends[0].get_texts()] == ["not a square", "upside down"]
