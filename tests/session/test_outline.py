"""What the workflow reads of a session while it builds the DAG never raises (spotcal.session.outline)."""

import os

import pytest
import yaml

from fixtures.small import write_small_session
from spotcal.session.outline import Outline, discover_sessions, outline, skipped_sessions, truth_notes


def session_yaml(folder, **keys):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "session.yaml").write_text(yaml.safe_dump({"format": "spotcal-session/1", **keys}))


@pytest.mark.parametrize(
    "make, problem",
    [
        (lambda f: (f / "session.yaml").mkdir(parents=True), "session.yaml is a folder, not a regular file"),
        (lambda f: (f.mkdir(), os.mkfifo(f / "session.yaml")), "session.yaml is a FIFO, not a regular file"),
        (lambda f: (f.mkdir(), (f / "session.yaml").write_bytes(b"\xff\xfe{[")), "session.yaml not a UTF-8 text file"),
        (lambda f: (f.mkdir(), (f / "session.yaml").symlink_to("/etc/hostname")), "session.yaml is a link to a file"),
        (lambda f: session_yaml(f, kind=["static"]), "kind ['static'] is not one of calibration, static"),
        (lambda f: session_yaml(f, kind="Static"), "kind 'Static' is not one of calibration, static"),
        (lambda f: (f.mkdir(), (f / "session.yaml").write_text("- a list\n")), None),
    ],
)
def test_an_unusable_session_yaml_plans_a_calibration_session_whose_detect_says_why(tmp_path, make, problem):
    make(tmp_path / "s")
    found = outline(tmp_path / "s")
    assert (found.kind, found.calibration, found.truth) == ("calibration", None, False)
    assert (found.settings_problem or "").startswith(problem or "") and bool(found.settings_problem) == bool(problem)


@pytest.mark.parametrize(
    "value, name", [("lab", "lab"), (5, None), (["lab"], None), ("../x", None), ("/etc", None), (None, None)]
)
def test_only_a_valid_session_name_is_taken_from_calibration(tmp_path, value, name):
    session_yaml(tmp_path / "s", kind="static", calibration=value)
    assert outline(tmp_path / "s") == Outline("static", name, names_calibration=True)


def test_truth_yaml_alone_is_truth_and_truth_dots_alone_is_noted(tmp_path):
    session_yaml(tmp_path / "a")
    (tmp_path / "a" / "truth.yaml").write_text("camera_in_base: []\n")
    assert (outline(tmp_path / "a").truth, outline(tmp_path / "a").truth_dots) == (True, False)
    assert truth_notes(tmp_path / "a") == []
    session_yaml(tmp_path / "b")
    (tmp_path / "b" / "truth_dots.csv").write_text("frame\n")
    assert (outline(tmp_path / "b").truth, outline(tmp_path / "b").truth_dots) == (False, False)
    [(path, note)] = truth_notes(tmp_path / "b")
    assert path.name == "truth_dots.csv" and note.startswith("warning: ignored without truth.yaml")
    os.mkfifo(tmp_path / "b" / "truth.yaml")
    assert [n for _, n in truth_notes(tmp_path / "b")][0] == "warning: ignored: is a FIFO, not a regular file"


def test_discovery_lists_folders_it_skips_with_why(tmp_path):
    periodic = "cell1_run_" + "0" * 20  # Snakemake's PeriodicWildcardError would stop every session
    for name in ("good", "bad name", "plan_study", periodic):
        write_small_session(tmp_path / name)
    (tmp_path / "notes").mkdir()  # no session.yaml: not a session at all
    assert discover_sessions(tmp_path) == ["good"]
    skipped = skipped_sessions(tmp_path)
    assert set(skipped) == {"bad name", "plan_study", periodic}
    assert skipped[periodic].startswith(f"skipped: session name '{periodic}' ends in '0' repeated 20 times or more")
    assert skipped["bad name"] == "skipped: session name 'bad name' may only contain letters, digits, '_' and '-'"
    assert skipped["plan_study"].startswith("skipped: the name 'plan_study' is reserved: results/plan_study/")


def test_the_outline_says_whether_session_yaml_names_a_robot(tmp_path):
    session_yaml(tmp_path / "a")
    session_yaml(tmp_path / "b", robot={"urdf": "irp6p"})
    session_yaml(tmp_path / "c", robot="irp6p")  # not a mapping: the loader says why, the planner is not run
    assert [outline(tmp_path / n).robot for n in "abc"] == [False, True, False]


def test_the_outline_says_whether_poses_csv_gives_effector_poses(tmp_path):
    for name, header in (("a", "frame,pose,file,q1,q2"), ("b", "frame,pose,file,x,y,z,qx,qy,qz,qw")):
        session_yaml(tmp_path / name)
        (tmp_path / name / "poses.csv").write_text(header + "\n")
    assert [outline(tmp_path / n).cartesian for n in "abc"] == [False, True, False]
