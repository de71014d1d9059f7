"""The session loader: round trip from Python objects, joint-angle sessions, names (issue 2 item 7).

`small_session` / `write_small_session` are also used by test_bad_input.py and test_fuzz.py.
"""

from dataclasses import replace

import cv2
import numpy as np
import pandas as pd
import pytest

from fixtures.small import small_session, write_session, write_small_session
from spotcal.core.camera import Camera
from spotcal.core.errors import SessionError
from spotcal.core.robot import load_robot, urdf_path
from spotcal.session.load import load_session
from spotcal.session.model import RobotRef
from spotcal.session.outline import discover_sessions, skipped_sessions


def assert_same_poses(got, expected, tol_m=1e-9, tol_deg=1e-7):
    assert len(got) == len(expected)
    for a, b in zip(got, expected):
        dt, dr = a.distance_to(b)
        assert dt < tol_m and dr < tol_deg


def test_round_trip_keeps_every_setting_and_pose(tmp_path):
    written = write_small_session(tmp_path / "s1")
    loaded = load_session(tmp_path / "s1")
    for name in ("kind", "camera", "detection", "capture", "robot", "name"):
        assert getattr(loaded, name) == getattr(written, name), name
    assert loaded.plate.side_m == written.plate.side_m
    assert_same_poses([loaded.plate.in_effector], [written.plate.in_effector])
    pd.testing.assert_frame_equal(loaded.frames[["frame", "pose", "file"]], written.frames)
    assert_same_poses(loaded.effector_in_base, written.effector_in_base)
    assert loaded.poses == [0, 1, 2, 3, 4]


def test_rewriting_a_loaded_session_gives_the_same_bytes(tmp_path):
    write_small_session(tmp_path / "a")
    write_session(tmp_path / "b", load_session(tmp_path / "a"))
    for name in ("session.yaml", "poses.csv"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_a_static_session_names_its_calibration_and_keeps_it_on_rewriting(tmp_path):
    base = small_session(tmp_path / "d")
    write_session(tmp_path / "d", replace(base, kind="static", effector_in_base=None, calibration="lab"))
    loaded = load_session(tmp_path / "d")
    assert (loaded.kind, loaded.calibration) == ("static", "lab")
    assert load_session(write_small_session(tmp_path / "c").folder).calibration is None
    write_session(tmp_path / "d2", loaded)
    assert (tmp_path / "d2" / "session.yaml").read_bytes() == (tmp_path / "d" / "session.yaml").read_bytes()


@pytest.mark.parametrize("urdf, dof", [("irp6p", 6), ("irp6ot", 7)])
def test_joint_angle_session_goes_through_the_robot_model(tmp_path, urdf, dof):
    robot = load_robot(str(urdf_path(urdf)))
    rng = np.random.default_rng(dof)
    q = rng.uniform(robot.lower_limits, robot.upper_limits, size=(4, dof))
    base = small_session(tmp_path / "j", poses=4, frames_per_pose=1)
    frames = base.frames.assign(**{f"q{j + 1}": q[:, j] for j in range(dof)})
    write_session(tmp_path / "j", replace(base, frames=frames, robot=RobotRef(urdf), effector_in_base=None))
    loaded = load_session(tmp_path / "j")
    assert loaded.robot == RobotRef(urdf)
    # poses.csv keeps 10 significant digits of each angle; 1e-8 rad on <2 m of arm is < 1e-7 m
    assert_same_poses(loaded.effector_in_base, [robot.effector_in_base(row) for row in q], tol_m=1e-7, tol_deg=1e-5)


def test_joint_session_equals_the_same_poses_written_as_xyz_quaternion(tmp_path):
    robot = load_robot(str(urdf_path("irp6p")))
    q = np.random.default_rng(1).uniform(robot.lower_limits, robot.upper_limits, size=(3, 6))
    base = small_session(tmp_path / "jq", poses=3, frames_per_pose=1)
    joints = replace(
        base, frames=base.frames.assign(**{f"q{j + 1}": q[:, j] for j in range(6)}), robot=RobotRef("irp6p")
    )
    write_session(tmp_path / "jq", joints)
    write_session(
        tmp_path / "xq",
        replace(base, folder=tmp_path / "xq", effector_in_base=load_session(tmp_path / "jq").effector_in_base),
    )
    assert_same_poses(
        load_session(tmp_path / "xq").effector_in_base, load_session(tmp_path / "jq").effector_in_base, 1e-8, 1e-6
    )


def test_session_yaml_wins_over_spots_cfg(tmp_path):
    write_small_session(tmp_path / "L")
    (tmp_path / "L" / "spots.cfg").write_text("a=9.0 cm\nmax_error=7.5\nhz_min=10\n")
    loaded = load_session(tmp_path / "L")
    assert loaded.plate.side_m == 0.05 and loaded.capture.max_error == 2.5  # session.yaml's
    assert loaded.detection.green.h == (60, 120)


def test_spots_cfg_fills_what_session_yaml_leaves_out(tmp_path):
    folder = tmp_path / "M"
    write_small_session(folder)
    (folder / "session.yaml").write_text(
        "format: spotcal-session/1\ncamera: {width: 64, height: 48, cx: 31.5, cy: 23.5}\n"
    )
    (folder / "spots.cfg").write_text("# legacy\na=9.0 cm\nhc_min=15\nhc_max=345\nfx=70 # px\n")
    loaded = load_session(folder)
    assert loaded.plate.side_m == pytest.approx(0.09)
    assert loaded.detection.red.h == (345, 15) and loaded.camera.fx == 70 and loaded.camera.fy == Camera().fy


@pytest.mark.parametrize("name", ["lab", "still_80", "A-1"])
def test_valid_session_names_load(tmp_path, name):
    write_small_session(tmp_path / name)
    assert load_session(tmp_path / name).name == name


@pytest.mark.parametrize("name", ["my session", "lab.v2", "x;rm -rf", "$(id)", "zażółć"])
def test_invalid_session_names_are_refused_by_the_loader_and_skipped_by_discovery(tmp_path, name):
    write_small_session(tmp_path / name)
    write_small_session(tmp_path / "good")
    with pytest.raises(SessionError, match="may only contain letters, digits"):
        load_session(tmp_path / name)
    assert discover_sessions(tmp_path) == ["good"]
    assert skipped_sessions(tmp_path) == {
        name: f"skipped: session name {name!r} may only contain letters, digits, '_' and '-'"
    }


def test_a_jpeg_frame_of_the_right_size_is_fine_and_a_wrong_size_one_is_named(tmp_path):
    from spotcal.session.frames import check_frames

    write_small_session(tmp_path / "jp")
    noise = np.random.default_rng(0).integers(0, 255, (48, 64, 3), dtype=np.uint8)
    (tmp_path / "jp" / "frames" / "0001.png").write_bytes(cv2.imencode(".jpg", noise)[1].tobytes())  # named by content
    (tmp_path / "jp" / "frames" / "0002.png").write_bytes(cv2.imencode(".jpg", noise[:40])[1].tobytes())
    found = check_frames(load_session(tmp_path / "jp"))
    assert found[["row", "frame", "status"]].values.tolist() == [[3, 2, "wrong_size"]]


def test_the_workflow_copy_of_the_schema_is_the_same_file():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    assert (root / "workflow/schemas/session.schema.yaml").read_bytes() == (
        root / "src/spotcal/session/session.schema.yaml"
    ).read_bytes()
