"""What a session may name and how big it may be (spotcal.session.limits, docs/robustness.md)."""

import os

import numpy as np
import pandas as pd
import pytest

from fixtures.files import edit_yaml, zeros_png
from fixtures.small import SMALL_CAMERA, write_small_session
from spotcal.core.errors import SessionError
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
