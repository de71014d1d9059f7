"""What a session may name and how big it may be (spotcal.session.limits, docs/robustness.md)."""

import contextlib
import os
import shutil
import signal
import time

import numpy as np
import pandas as pd
import pytest

from fixtures.boards import CAMERA as BOARD_CAMERA
from fixtures.boards import write_board_session
from fixtures.files import edit_csv, edit_yaml, zeros_png
from fixtures.small import SMALL_CAMERA, write_small_session
from spotcal.core.errors import SessionError
from spotcal.core.robot import load_robot, urdf_path
from spotcal.session import frames, limits
from spotcal.session.frames import frame_problem
from spotcal.session.limits import MAX_ID, check_ids, session_file
from spotcal.session.load import load_session


def test_a_file_is_named_only_inside_its_session(tmp_path):
    (tmp_path / "s" / "frames").mkdir(parents=True)
    (tmp_path / "s" / "frames" / "a.png").write_bytes(b"")
    (tmp_path / "elsewhere.cfg").write_text("a=7\n")
    (tmp_path / "s" / "inside.png").symlink_to(tmp_path / "s" / "frames" / "a.png")
    (tmp_path / "s" / "spots.cfg").symlink_to(tmp_path / "elsewhere.cfg")
    assert session_file(tmp_path / "s", "inside.png") == tmp_path / "s" / "inside.png"  # a link that stays inside
    with pytest.raises(SessionError, match=r"spots.cfg: is a link to a file outside the session folder"):
        session_file(tmp_path / "s", "spots.cfg")
    for name in ("../elsewhere.cfg", str(tmp_path / "elsewhere.cfg")):
        with pytest.raises(SessionError, match=r"is a file outside the session folder"):
            session_file(tmp_path / "s", name)


def test_ids_beyond_2_53_are_refused_and_the_largest_exact_ones_stay_apart():
    ids = pd.Series([1e19, 2e19])
    with pytest.raises(SessionError, match=r"column 'pose' is 1e\+19: ids must be whole numbers within ±2\*\*53") as e:
        check_ids(ids, "pose", "poses.csv")
    assert e.value.row == 1
    kept = check_ids(pd.Series([float(MAX_ID - 1), float(MAX_ID - 2), -float(MAX_ID - 1)]), "frame", "poses.csv")
    assert kept.dtype == np.int64 and kept.nunique() == 3
    with pytest.raises(SessionError, match=r"column 'frame' must be a whole number, got 2.5"):
        check_ids(pd.Series([1.0, 2.5]), "frame", "poses.csv")


def test_poses_csv_over_the_row_limit_is_refused_before_it_is_all_parsed(tmp_path, monkeypatch):
    write_small_session(tmp_path / "s")  # 10 rows
    monkeypatch.setattr(frames, "MAX_FRAMES", 9)
    monkeypatch.setattr(limits, "MAX_FRAMES", 9)
    with pytest.raises(SessionError, match=r"poses.csv: more than 9 rows \(frames\)"):
        load_session(tmp_path / "s")
    monkeypatch.setattr(limits, "MAX_POSES", 4)  # 5 poses
    monkeypatch.setattr(limits, "MAX_FRAMES", 10)
    monkeypatch.setattr(frames, "MAX_FRAMES", 10)
    with pytest.raises(SessionError, match=r"poses.csv: 5 distinct poses, more than the limit of 4"):
        load_session(tmp_path / "s")


def test_more_poses_than_the_engine_calibrates_in_minutes_are_refused_by_name(tmp_path):
    write_board_session(tmp_path / "most", frames=limits.MAX_POSES)
    assert len(load_session(tmp_path / "most").poses) == 300
    write_board_session(tmp_path / "more", frames=limits.MAX_POSES + 1)
    with pytest.raises(SessionError, match=r"poses.csv: 301 distinct poses, more than the limit of 300: the calib"):
        load_session(tmp_path / "more")


def test_a_camera_of_too_many_pixels_is_refused(tmp_path):
    write_small_session(tmp_path / "s")
    edit_yaml(tmp_path / "s", "width: 64", "width: 100000")
    edit_yaml(tmp_path / "s", "height: 48", "height: 1000")
    with pytest.raises(
        SessionError, match=r"camera: width x height 100000x1000 = 100000000 pixels, more than the limit"
    ):
        load_session(tmp_path / "s")


def test_frames_that_must_not_be_decoded_are_named_without_opening_them(tmp_path):
    os.mkfifo(tmp_path / "fifo.png")
    assert frame_problem(tmp_path / "fifo.png", SMALL_CAMERA) == ("unreadable", "is a FIFO, not a regular file")
    (tmp_path / "bomb.png").write_bytes(zeros_png(20000, 20000))  # PIL itself refuses this one
    status, message = frame_problem(tmp_path / "bomb.png", SMALL_CAMERA)
    assert status == "unreadable" and message.startswith("image too large (more than the limit of 50000000 pixels")
    (tmp_path / "large.png").write_bytes(zeros_png(10000, 6000))  # under PIL's limit, over ours
    assert frame_problem(tmp_path / "large.png", SMALL_CAMERA) == (
        "unreadable",
        "image too large (10000x6000 = 60000000 pixels, more than the limit of 50000000)",
    )


PERIODIC = ["cell1_run_00000000000000000000", "a" * 20, "x_" + "ab" * 20, "run-" + "0" * 150, "s" + "abc_" * 25]
NOT_PERIODIC = ["cell1_run_0000000000000000000", "cell1_run_00000000000000000000_a", "ab" * 19 + "b", "good", "0"]


@pytest.mark.parametrize("name", PERIODIC + NOT_PERIODIC)
def test_a_name_is_refused_exactly_when_snakemake_would_take_it_for_a_periodic_wildcard(name):
    from snakemake.io import PeriodicityDetector

    periodic = PeriodicityDetector().is_periodic(name) is not None
    assert periodic == (name in PERIODIC)
    assert (limits.periodic_suffix(name) is not None) == periodic
    if periodic:
        with pytest.raises(SessionError, match=r"repeated 20 times or more, which Snakemake refuses in a wildcard"):
            limits.check_session_name(name)
    else:
        assert limits.check_session_name(name) == name


def test_the_periodic_rule_agrees_with_snakemakes_on_random_names():
    from snakemake.io import PeriodicityDetector

    detector, rng = PeriodicityDetector(), np.random.default_rng(0)
    for _ in range(2000):
        part = "".join(rng.choice(list("ab0_"), rng.integers(1, 4)))
        name = "".join(rng.choice(list("ab0_"), rng.integers(0, 5))) + part * int(rng.integers(15, 25))
        assert (limits.periodic_suffix(name) is not None) == (detector.is_periodic(name) is not None), name


@contextlib.contextmanager
def within(seconds):
    """Fail, instead of hanging, when the block takes longer (SIGALRM interrupts a blocking open)."""

    def late(signum, frame):
        raise TimeoutError(f"took more than {seconds} s (blocked on a FIFO?)")

    previous = signal.signal(signal.SIGALRM, late)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    started = time.monotonic()
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert time.monotonic() - started < seconds


def _plate_session(folder, name):
    write_small_session(folder)
    if name == "spots.cfg":
        (folder / name).write_text("a=7.0\n")
    if name == "robot.urdf":
        robot = load_robot(str(urdf_path("irp6p")))
        table = pd.read_csv(folder / "poses.csv").drop(columns=["x", "y", "z", "qx", "qy", "qz", "qw"])
        q = np.random.default_rng(0).uniform(robot.lower_limits, robot.upper_limits, size=(len(table), 6))
        table.assign(**{f"q{j + 1}": q[:, j] for j in range(6)}).to_csv(folder / "poses.csv", index=False)
        shutil.copy(urdf_path("irp6p"), folder / name)
        edit_yaml(folder, "format: spotcal-session/1", "format: spotcal-session/1\nrobot: {urdf: robot.urdf}")


def _board_session(folder, name):
    if name == "target_points.csv":
        write_board_session(folder, "points", camera=BOARD_CAMERA)
    else:
        write_board_session(folder, "chessboard", camera={"width": 640, "height": 480}, observations=name)
        pd.DataFrame({"frame": [0, 1], "point": [0, 1], "u": [1.0, 2.0], "v": [3.0, 4.0]}).to_csv(
            folder / name, index=False
        )


NAMED = {
    "session.yaml": _plate_session,
    "spots.cfg": _plate_session,
    "poses.csv": _plate_session,
    "robot.urdf": _plate_session,
    "observations.csv": _board_session,
    "target_points.csv": _board_session,
}


@pytest.mark.parametrize("how", ["fifo", "link-out"])
@pytest.mark.parametrize("name", sorted(NAMED))
def test_a_fifo_or_a_link_out_in_each_file_a_session_names_is_refused_at_once(tmp_path, name, how):
    """Issue 29: observations.csv and target_points.csv were read with plain pd.read_csv: a FIFO hung
    the job (and, with --cores 1, every session after it), a link out was read and used."""
    folder, outside = tmp_path / "s", tmp_path / "outside"
    outside.mkdir()
    NAMED[name](folder, name)
    load_session(folder)  # as written, it loads
    if how == "fifo":
        (folder / name).unlink()
        os.mkfifo(folder / name)
        why = "is a FIFO, not a regular file"
    else:
        shutil.move(folder / name, outside / name)
        (folder / name).symlink_to(outside / name)
        why = "is a link to a file outside the session folder"
    with within(1.0), pytest.raises(SessionError, match=why) as caught:
        load_session(folder)
    assert name in str(caught.value)


@pytest.mark.parametrize("how", ["fifo", "link-out"])
def test_a_fifo_or_a_link_out_as_a_frame_is_an_unusable_frame_at_once(tmp_path, how):
    session = write_small_session(tmp_path / "s")
    name = str(session.frames["file"].iloc[2])
    (tmp_path / "s" / name).unlink()
    if how == "fifo":
        os.mkfifo(tmp_path / "s" / name)
        with within(1.0):
            found = frames.check_frames(load_session(tmp_path / "s"))
        assert list(found[["row", "file", "status", "message"]].iloc[0]) == [
            3,
            name,
            "unreadable",
            "is a FIFO, not a regular file",
        ]
    else:
        (tmp_path / "s" / name).symlink_to(tmp_path / "elsewhere.png")
        with within(1.0), pytest.raises(SessionError, match=f"file '{name}' lies outside the session folder"):
            load_session(tmp_path / "s")


def test_observations_csv_a_folder_is_refused_by_name(tmp_path):
    folder = tmp_path / "s"
    _board_session(folder, "observations.csv")
    (folder / "observations.csv").unlink()
    (folder / "observations.csv").mkdir()
    with pytest.raises(
        SessionError, match=r"session.yaml: observations: 'observations.csv': is a folder, not a regular"
    ):
        load_session(folder)


@pytest.mark.parametrize(
    "column, value, why",
    [
        ("u", 1e300, r"column 'u' is 1e\+300, outside -64\.\.704 \(pixels of the 640x480 image and 10% around it\)"),
        ("v", -49.0, r"column 'v' is -49, outside -48\.\.528"),
        ("x", 1500.0, r"column 'x' is 1500, outside -100\.\.100 \(metres; no lab is larger than 100 m"),
        ("point", 1e300, r"column 'point' is 1e\+300: ids must be whole numbers within"),
    ],
)
def test_observations_out_of_range_are_refused_at_their_row_of_the_users_file(tmp_path, column, value, why):
    folder = tmp_path / "s"
    _board_session(folder, "observations.csv")
    table = pd.read_csv(folder / "observations.csv").assign(x=0.1, y=0.2, z=1.0).astype(float)
    table.loc[1, column] = value
    table.to_csv(folder / "observations.csv", index=False)
    with pytest.raises(SessionError, match=why) as caught:
        load_session(folder)
    assert (caught.value.path, caught.value.row) == (folder / "observations.csv", 2)


def test_observations_without_a_stated_size_are_within_a_million_pixels(tmp_path):
    folder = tmp_path / "s"
    write_board_session(folder, "chessboard", observations="observations.csv", files=True)
    pd.DataFrame({"frame": [0], "point": [0], "u": [2e6], "v": [3.0]}).to_csv(folder / "observations.csv", index=False)
    with pytest.raises(SessionError, match=r"column 'u' is 2e\+06, outside -1e\+06\.\.1e\+06 \(pixels; no image"):
        load_session(folder)


def test_target_points_and_arm_positions_lie_within_a_lab(tmp_path):
    write_board_session(tmp_path / "t", "points", camera=BOARD_CAMERA)
    points = pd.read_csv(tmp_path / "t" / "target_points.csv")
    points.loc[2, "z"] = 250.0
    points.to_csv(tmp_path / "t" / "target_points.csv", index=False)
    with pytest.raises(SessionError, match=r"target_points.csv, row 3: column 'z' is 250, outside -100\.\.100"):
        load_session(tmp_path / "t")
    write_small_session(tmp_path / "p")
    edit_csv(tmp_path / "p", 2, "y", "-1e300")
    with pytest.raises(SessionError, match=r"poses.csv, row 2: column 'y' is -1e\+300, outside -100\.\.100"):
        load_session(tmp_path / "p")
