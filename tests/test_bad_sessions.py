"""One session cannot stop the others (issue 15, items 1, 3, 4, 6 and its "Must show").

One raw folder holds a good session, a session whose truth.yaml has only a measured
camera_in_base, and one folder per hostile input of the issue's tables (and the broken joint
angle of issue 7): unreadable, hostile or inconsistent session.yaml contents, kinds and
`calibration:` references read while the DAG is built, FIFOs, links and paths out of the session,
an alias bomb, a decompression bomb, 10⁶ rows, ids beyond 2**53, settings or a plate that make
(nearly) every frame fail, names the workflow cannot take. One Snakemake run over all of it,
killed once on the way and run again as `make report` does; then every case states what it must
have left: a problems.csv row (file, row, stage, message) and an index row, while the good and the
measured-truth sessions are calibrated and the raw folder is byte-identical.
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import pytest
import yaml

from fixtures.boards import CAMERA as BOARD_CAMERA
from fixtures.boards import restricted_board_session, write_board_session
from fixtures.files import edit_csv, edit_yaml, snapshot, zeros_png
from spotcal.core.robot import urdf_path
from spotcal.problems import read_problems
from spotcal.runlock import lock_results
from spotcal.sim import simulate_session

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
S, P = "session.yaml", "poses.csv"
SETUPS = ("eye_to_hand", "eye_in_hand")


def fifo(name):
    def make(folder, outside):
        (folder / name).unlink()
        os.mkfifo(folder / name)

    return make


def link_out(name, text=None):
    """``name`` becomes a link to a file outside the session (with the session's own content, or ``text``)."""

    def make(folder, outside):
        target = outside / f"{folder.name}-{Path(name).name}"
        if text is None:
            shutil.move(folder / name, target)
        else:
            target.write_text(text)
        (folder / name).symlink_to(target)

    return make


def write(name, text):
    return lambda folder, outside: (folder / name).write_text(text)


def yaml_edit(old, new):
    return lambda folder, outside: edit_yaml(folder, old, new)


def static_naming(value):
    return yaml_edit("kind: calibration", f"kind: static\ncalibration: {value}")


def alias_bomb(folder, outside):
    """Nine levels of nine aliases: 521 bytes that expand to 9**9 values."""
    lines = [
        "format: spotcal-session/1",
        "description: the billion laughs, nine levels of nine aliases, 9**9 values in all",
        'a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]',
    ]
    for previous, name in zip("abcdefgh", "bcdefghi"):
        lines.append(f"{name}: &{name} [" + ", ".join([f"*{previous}"] * 9) + "]")
    text = "\n".join(lines) + "\n"
    assert len(text) == 521, len(text)
    (folder / S).write_text(text)


def decompression_bomb(row):
    def make(folder, outside):
        (folder / f"frames/{row - 1:04d}.png").unlink()
        (folder / f"frames/{row - 1:04d}.png").write_bytes(zeros_png(20000, 20000))

    return make


def frame_fifo(row):
    return fifo(f"frames/{row - 1:04d}.png")


def million_rows(folder, outside):
    rows = "".join(f"{i},{i // 10},frames/0000.png\n" for i in range(1_000_000))
    (folder / P).write_text("frame,pose,file\n" + rows)


def huge_pose_ids(folder, outside):
    table = pd.read_csv(folder / P, dtype=str)
    table["pose"] = table["pose"].map({"0": "1e19", "1": "2e19"}).fillna(table["pose"])
    table.to_csv(folder / P, index=False)


def urdf(value, link=False):
    """The robot model (the joint angles' kinematics) from ``value``, a path leading out of the
    session, or with ``link`` a link to a copy outside it."""

    def make(folder, outside):
        edit_yaml(folder, "robot: {urdf: irp6p, frame: effector}", f"robot: {{urdf: '{value}', frame: effector}}")
        shutil.copy(urdf_path("irp6p"), outside / "irp6p.urdf")
        if link:
            (folder / value).symlink_to(outside / "irp6p.urdf")

    return make


def points_session(breakage):
    """The session as a spotcal-session/2 one of a measured points target whose observations.csv
    gives its points (no images), then ``breakage``."""

    def make(folder, outside):
        shutil.rmtree(folder)
        write_board_session(folder, "points", camera=BOARD_CAMERA, observations="observations.csv")
        observed = {"frame": [0, 0, 1, 1], "point": [0, 1, 0, 1], "u": [100.0, 200, 110, 210], "v": [50.0, 60, 55, 65]}
        pd.DataFrame(observed).to_csv(folder / "observations.csv", index=False)
        breakage(folder, outside)

    return make


def observations_u(value):
    def make(folder, outside):
        table = pd.read_csv(folder / "observations.csv", dtype=str)
        table.loc[1, "u"] = value
        table.to_csv(folder / "observations.csv", index=False)

    return make


def board_session(scenario, breakage=None, seed=29, poses=8, **options):
    """The session as a rendered board session of the twin (``poses`` poses), then ``breakage``."""

    def make(folder, outside):
        shutil.rmtree(folder)
        simulate_session(folder, scenario, seed, poses=poses, **options)
        if breakage is not None:
            breakage(folder, outside)

    return make


def restricted(motion, setup, mount_known=True):
    """A rendered chessboard session whose arm poses differ only by ``motion`` (issue 29, item 4)."""

    def make(folder, outside):
        shutil.rmtree(folder)
        restricted_board_session(folder, motion, setup, mount_known=mount_known)

    return make


def truth_of_the_other_setup(folder, outside):
    """truth.yaml (and truth_points.csv) of an eye-in-hand session in an eye-to-hand one."""
    other = outside / f"{folder.name}-eye-in-hand"
    simulate_session(other, "chessboard", 30, poses=4, setup="eye_in_hand")
    for name in ("truth.yaml", "truth_points.csv"):
        shutil.copy(other / name, folder / name)


def rows_column(column, value):
    """Every row of poses.csv gets ``value`` in ``column``."""

    def make(folder, outside):
        table = pd.read_csv(folder / P, dtype=str)
        table[column] = value
        table.to_csv(folder / P, index=False)

    return make


def readings_one_pose_late(folder, outside):
    """Each row gets the next row's arm reading (recorded one pose late); the last row goes."""
    table = pd.read_csv(folder / P)
    reading = [c for c in table.columns if c not in ("frame", "pose", "file")]
    table[reading] = table[reading].shift(-1)
    table.iloc[:-1].to_csv(folder / P, index=False)


def rows_sorted_by_file_name(folder, outside):
    """The images renamed frame_0.png, frame_1.png, ... (no leading zeros) and the rows listed in
    file-name order (frame_10 before frame_2) beside the readings in the order they were taken."""
    table = pd.read_csv(folder / P)
    for row, name in enumerate(table["file"]):
        (folder / name).rename(folder / f"frames/frame_{row}.png")
    table["file"] = sorted(f"frames/frame_{row}.png" for row in range(len(table)))
    table.to_csv(folder / P, index=False)


def stated_square(factor):
    """session.yaml's chessboard square times ``factor`` (the board as printed stays)."""

    def make(folder, outside):
        square = yaml.safe_load((folder / S).read_text())["target"]["square"]
        edit_yaml(folder, f"square: {square}", f"square: {square * factor:g}")

    return make


square_in_millimetres = stated_square(1000)  # millimetres where metres are read
square_three_percent_large = stated_square(1.03)


def focal_length_in_millimetres(folder, outside):
    fx = yaml.safe_load((folder / S).read_text())["camera"]["fx"]
    edit_yaml(folder, f"fx: {fx}", "fx: 4.8")


def folder_instead(name):
    def make(folder, outside):
        (folder / name).unlink()
        (folder / name).mkdir()

    return make


def session_yaml_is_a_folder(folder, outside):
    (folder / S).unlink()
    (folder / S).mkdir()


def truth_only_camera_in_base(folder, outside):
    """A captured session with a laser tracker's camera_in_base: truth.yaml holds nothing else."""
    truth = yaml.safe_load((folder / "truth.yaml").read_text())
    (folder / "truth.yaml").write_text(yaml.safe_dump({"camera_in_base": truth["camera_in_base"]}))
    (folder / "truth_dots.csv").unlink()


def focal_length_ten_percent_up(folder, outside):
    text = (folder / S).read_text()
    fx = yaml.safe_load(text)["camera"]["fx"]
    edit_yaml(folder, f"fx: {fx}", f"fx: {fx * 1.1}")


@dataclass(frozen=True)
class Case:
    """One hostile input: the session folder it breaks (several cases may share one), how, and
    the problems.csv row it must leave: file (relative to the raw session folder, or with
    ``results/`` to its results folder), row, stage, and a regular expression the message matches."""

    name: str
    session: str
    breakage: object
    file: str
    row: int | None
    stage: str
    message: str


UNREAD = r"frame {} \(frames/{:04d}.png\): the image cannot be read \(unreadable: {}"
CASES = [
    Case(
        "kind-foo",
        "kind_foo",
        yaml_edit("kind: calibration", "kind: foo"),
        S,
        None,
        "detect",
        r"^kind: 'foo' is not one of \['calibration', 'static'\]$",
    ),
    Case(
        "kind-null",
        "kind_null",
        yaml_edit("kind: calibration", "kind: null"),
        S,
        None,
        "detect",
        r"^kind: None is not one of \['calibration', 'static'\]$",
    ),
    Case(
        "kind-capitalised",
        "kind_Static",
        yaml_edit("kind: calibration", "kind: Static"),
        S,
        None,
        "detect",
        r"^kind: 'Static' is not one of",
    ),
    Case(
        "kind-a-list",
        "kind_list",
        yaml_edit("kind: calibration", "kind: [static]"),
        S,
        None,
        "detect",
        r"^kind: \['static'\] is not one of",
    ),
    Case(
        "calibration-a-number",
        "cal_number",
        static_naming("5"),
        S,
        None,
        "detect",
        r"^calibration: 5 is not of type 'string'$",
    ),
    Case(
        "calibration-a-list",
        "cal_list",
        static_naming("[good]"),
        S,
        None,
        "detect",
        r"^calibration: \['good'\] is not of type 'string'$",
    ),
    Case(
        "calibration-a-relative-path",
        "cal_up",
        static_naming("../x"),
        S,
        None,
        "detect",
        r"^calibration: '\.\./x' does not match '\^\[A-Za-z0-9_-\]\+\$'$",
    ),
    Case(
        "calibration-an-absolute-path",
        "cal_abs",
        static_naming("/etc"),
        S,
        None,
        "detect",
        r"^calibration: '/etc' does not match",
    ),
    Case(
        "calibration-a-missing-session",
        "cal_missing",
        static_naming("nowhere"),
        S,
        None,
        "thesis",
        r"^calibration: 'nowhere' is not a calibration session of this run: it must name a folder beside this one",
    ),
    Case(
        "session-yaml-a-folder",
        "yaml_folder",
        session_yaml_is_a_folder,
        S,
        None,
        "detect",
        r"^is a folder, not a regular file$",
    ),
    Case("session-yaml-a-fifo", "yaml_fifo", fifo(S), S, None, "detect", r"^is a FIFO, not a regular file$"),
    Case("session-yaml-empty", "yaml_empty", write(S, ""), S, None, "detect", r"^expected a mapping"),
    Case(
        "session-yaml-an-alias-bomb",
        "yaml_bomb",
        alias_bomb,
        S,
        None,
        "detect",
        r"^more than 100000 values once its YAML aliases are expanded \(an alias bomb\?\); refused$",
    ),
    Case(
        "session-yaml-a-link-out",
        "yaml_link",
        link_out(S),
        S,
        None,
        "detect",
        r"^is a link to a file outside the session folder; a session may only name its own files$",
    ),
    Case("poses-a-fifo", "poses_fifo", fifo(P), P, None, "detect", r"^is a FIFO, not a regular file$"),
    Case(
        "poses-a-link-out",
        "poses_link",
        link_out(P),
        P,
        None,
        "detect",
        r"^is a link to a file outside the session folder",
    ),
    Case(
        "poses-a-million-rows",
        "poses_million",
        million_rows,
        P,
        None,
        "detect",
        r"^more than 100000 rows \(frames\); the limit keeps a session's analysis within hours$",
    ),
    Case(
        "pose-ids-beyond-2-53",
        "pose_ids",
        huge_pose_ids,
        P,
        1,
        "detect",
        r"^column 'pose' is 1e\+19: ids must be whole numbers within ±2\*\*53 \(±9007199254740992\)$",
    ),
    Case(
        "joint-angle-not-a-number",
        "broken",
        lambda f, o: edit_csv(f, 4, "q3", "twelve"),
        P,
        4,
        "detect",
        r"^column 'q3' is 'twelve', not a finite number$",
    ),
    # the files a spotcal-session/2 names (issue 29): a FIFO there hung the job, a link out was read
    *[
        Case(
            f"{name.replace('_', '-').removesuffix('.csv')}-{label}",
            f"{name.removesuffix('.csv')}_{label.split('-')[-1]}",
            points_session(breakage(name)),
            S,
            None,
            "detect",
            rf"^{key}: '{name}': {why}",
        )
        for key, name in (("observations", "observations.csv"), ("target/points", "target_points.csv"))
        for label, breakage, why in (
            ("a-fifo", fifo, r"is a FIFO, not a regular file$"),
            ("a-link-out", link_out, r"is a link to a file outside the session folder"),
        )
    ],
    Case(
        "observations-a-folder",
        "observations_folder",
        points_session(folder_instead("observations.csv")),
        S,
        None,
        "detect",
        r"^observations: 'observations.csv': is a folder, not a regular file$",
    ),
    Case(
        "observations-u-1e300",
        "observations_huge",
        points_session(observations_u("1e300")),
        "observations.csv",
        2,
        "detect",
        r"^column 'u' is 1e\+300, outside -64\.\.704 \(pixels of the 640x480 image and 10% around it\)$",
    ),
    Case(
        "spots-cfg-a-link-out",
        "spots_link",
        link_out("spots.cfg", "a=7.0\n"),
        "spots.cfg",
        None,
        "detect",
        r"^is a link to a file outside the session folder",
    ),
    Case(
        "urdf-a-path-out",
        "urdf_path",
        urdf("../../outside/irp6p.urdf"),
        S,
        None,
        "detect",
        r"^robot/urdf: '\.\./\.\./outside/irp6p\.urdf': is a file outside the session folder",
    ),
    Case(
        "urdf-a-link-out",
        "urdf_link",
        urdf("robot.urdf", link=True),
        S,
        None,
        "detect",
        r"^robot/urdf: 'robot\.urdf': is a link to a file outside the session folder",
    ),
    Case(
        "frame-a-link-out",
        "frame_link",
        link_out("frames/0002.png"),
        P,
        3,
        "detect",
        r"^file 'frames/0002\.png' lies outside the session folder$",
    ),
    # one folder, several frame and truth problems that do not stop it: it is calibrated all the same
    Case(
        "frame-a-fifo",
        "frames",
        frame_fifo(4),
        P,
        4,
        "detect",
        UNREAD.format(3, 3, r"is a FIFO, not a regular file\)$"),
    ),
    Case(
        "frame-a-decompression-bomb",
        "frames",
        decompression_bomb(7),
        P,
        7,
        "detect",
        UNREAD.format(
            6, 6, r"image too large \(more than the limit of 50000000 pixels; Image size \(400000000 pixels\)"
        ),
    ),
    Case(
        "truth-yaml-a-fifo",
        "frames",
        fifo("truth.yaml"),
        "truth.yaml",
        None,
        "detect",
        r"^warning: ignored: is a FIFO, not a regular file$",
    ),
    Case(
        "truth-dots-without-truth-yaml",
        "frames",
        lambda f, o: None,
        "truth_dots.csv",
        None,
        "detect",
        r"^warning: ignored without truth.yaml \(the accuracy needs its camera_in_base\)$",
    ),
    # issue 29, items 4 and 5: the arm's motions, and causes that used to show only as their consequences
    *[
        Case(
            f"board-pure-translations-{setup.replace('_', '-')}",
            f"translations_{setup}",
            restricted("translations", setup),
            P,
            None,
            "calibrate",
            r"^the arm poses differ by translations only \(the largest rotation between two poses is [^)]*°\): .*; "
            rf"add poses with the {'target' if setup == 'eye_to_hand' else 'camera'} \(the effector\) turned",
        )
        for setup in ("eye_to_hand", "eye_in_hand")
    ],
    *[
        Case(
            f"board-one-axis-rotations-{setup.replace('_', '-')}",
            f"one_axis_{setup}",
            restricted("one_axis", setup, mount_known=False),
            P,
            None,
            "calibrate",
            rf"^the arm turns about one axis only \(the rotations between poses spread .* of the "
            rf"{'base' if setup == 'eye_to_hand' else 'effector'} frame.*\): .*add poses with the",
        )
        for setup in ("eye_to_hand", "eye_in_hand")
    ],
    Case(
        "charuco-wrong-dictionary",
        "charuco_dictionary",
        board_session("charuco", yaml_edit("DICT_4X4_50", "DICT_5X5_100")),
        S,
        None,
        "intrinsics",
        r"^target: the charuco session.yaml describes is not in the images: 0 pose\(s\) of 8 with the target found, "
        r"3 needed; 8 of 8 frames not_found \(frames.csv, frame 0: 0 ChArUco corners from 0 DICT_5X5_100 markers",
    ),
    Case(
        "chessboard-pattern-in-squares",
        "chessboard_squares",
        board_session("chessboard", yaml_edit("pattern: [9, 6]", "pattern: [10, 7]")),
        S,
        None,
        "intrinsics",
        r"^target: the chessboard session.yaml describes is not in the images: .*no 10x7-corner chessboard found\); "
        r"check the target block \(pattern counts the inner corners",
    ),
    Case(
        "every-row-one-image",
        "one_image",
        rows_column("file", "frames/0000.png"),
        P,
        3,
        "detect",
        r"^file 'frames/0000.png' is named at pose 0 \(row 1\) and at pose 1: an image is taken at one arm pose",
    ),
    Case(
        "every-frame-one-pose",
        "one_pose",
        rows_column("pose", "0"),
        P,
        3,
        "detect",
        r"^row 3 gives pose 0 another arm reading than row 1 .*: the frames of one pose share its reading",
    ),
    Case(
        "focal-length-in-millimetres",
        "fx_mm",
        focal_length_in_millimetres,
        S,
        None,
        "detect",
        r"^camera: fx 4.8 is less than any lens gives on a 768x576 image .*; fx is in pixels .*not millimetres$",
    ),
    Case(
        "observations-of-two-points",
        "observations_few",
        points_session(lambda folder, outside: None),
        P,
        1,
        "detect",
        r"^frame 0: observations.csv gives fewer than 4 of its points, too few for a view's pose; left out$",
    ),
    Case(
        "truth-of-the-other-setup",
        "truth_other",
        board_session("chessboard", truth_of_the_other_setup),
        "truth.yaml",
        None,
        "calibrate",
        r"^warning: no accuracy against the truth: setup: eye_in_hand, but the session is eye_to_hand",
    ),
    # issue 29, items 3 and 5: readings paired with the wrong images, named before every view is inconsistent
    Case(
        "readings-one-pose-late",
        "readings_late",
        board_session("chessboard", readings_one_pose_late, poses=12),
        P,
        1,
        "detect",
        r"^the arm readings are paired with the wrong images: [0-5] of 11 views agree with the robot as read, "
        r"(9|10) of 10 when each image belongs to the reading poses.csv gives the pose before it: move every reading "
        r"one pose later",
    ),
    Case(
        "rows-sorted-by-file-name",
        "rows_sorted",
        board_session("chessboard", rows_sorted_by_file_name, poses=12),
        P,
        3,
        "detect",
        r"^the arm readings are paired with the wrong images: [0-5] of 12 views agree with the robot as read, "
        r"1[12] of 12 when poses.csv lists the images in file-name order \(frames/frame_11.png before "
        r"frames/frame_2.png\) beside readings in the order they were taken: list the rows by the images' numbers",
    ),
    # issue 29, item 3 (scale): a square in millimetres is refused, one 3 % off named and calibrated
    Case(
        "square-in-millimetres",
        "square_mm",
        board_session("chessboard", square_in_millimetres),
        S,
        None,
        "calibrate",
        r"^the calibration puts the camera \d+(\.\d+)? m from the robot's base \(camera_in_base of [a-z_]+\), farther "
        r"than any lab \(5 m\); not exported: check the units of target/square",
    ),
    Case(
        "square-three-percent-large",
        "square_large",
        board_session("chessboard", square_three_percent_large),
        S,
        None,
        "calibrate",
        r"^warning: the chessboard's squares look [23]\.\d+ ± 0\.\d+ % smaller than stated \(the target measures "
        r"0\.9\d+ times its stated size against the arm's translations\): measure the print",
    ),
    # (nearly) every frame rejected: the detect figures used to crash (KeyError: "['ok'] not in index")
    Case(
        "focal-length-ten-percent-up",
        "fx_up",
        focal_length_ten_percent_up,
        "results/frames.csv",
        None,
        "calibrate",
        r"^only 1 usable pose\(s\); calibration needs at least 4 \(thesis §4.1\)$",
    ),
]
# What the run is asked for per session (frames.csv where detect is all a case needs): every
# stage a case reaches, without the plan and report jobs of sessions that do not need them.
TARGETS = {
    "good": ["report.html"],
    "measured": ["calibration.json"],
    "frames": ["detect_figures.json"],
    "fx_up": ["calibration.json"],
    "upside_down": ["calibration.json"],
    "cal_missing": ["thesis_figures.json"],
    **{f"{motion}_{setup}": ["calibration.json"] for motion in ("translations", "one_axis") for setup in SETUPS},
    "charuco_dictionary": ["camera.json"],
    "chessboard_squares": ["camera.json"],
    "truth_other": ["calibration.json"],
    "square_mm": ["calibration.json"],
    "square_large": ["calibration.json"],
    "good_board": ["report.html"],
}
UPSIDE_DOWN = Case("plate-upside-down-at-every-pose", "upside_down", None, P, 1, "detect", r"appears upside down")
GOES_ON = {"frames", "truth_other", "observations_few", "square_large"}  # their problems do not stop them
PERIODIC = "cell1_run_" + "0" * 20  # Snakemake's PeriodicWildcardError stopped every session (issue 29)
SKIPPED = {
    "bad name": "skipped: session name 'bad name' may only contain",
    "plan_study": "is reserved",
    PERIODIC: f"skipped: session name '{PERIODIC}' ends in '0' repeated 20 times or more, which Snakemake refuses",
}
CALIBRATED = ("good", "measured", "good_board")


def build_raw(raw: Path, outside: Path, good: Path, upside_down: Path) -> None:
    for case in CASES:
        folder = raw / case.session
        if not folder.exists():
            shutil.copytree(good, folder)
        case.breakage(folder, outside)
    shutil.copytree(good, raw / "good")
    shutil.copytree(good, raw / "measured")
    truth_only_camera_in_base(raw / "measured", outside)
    shutil.copytree(upside_down, raw / UPSIDE_DOWN.session)
    (raw / "good_board").mkdir()
    board_session("chessboard")(raw / "good_board", outside)  # the board cases' good session
    for name in SKIPPED:
        shutil.copytree(good, raw / name)


def targets(tmp_path: Path) -> list[str]:
    sessions = sorted({c.session for c in CASES} | {*CALIBRATED, UPSIDE_DOWN.session})
    return [str(tmp_path / "results" / s / name) for s in sessions for name in TARGETS.get(s, ["frames.csv"])]


def snakemake_command(tmp_path: Path, *targets: str) -> list[str]:
    config = [
        f"raw_dir={tmp_path / 'raw'}",
        f"results_dir={tmp_path / 'results'}",
        f"logs_dir={tmp_path / 'logs'}",
        "simulate=false",
        "plan={study: false}",  # the planning study takes minutes
    ]
    return [SNAKEMAKE, "--cores", "2", *targets, "--config", *config]


def killed_on_the_way(command: list[str], tmp_path: Path) -> None:
    """Start the run, SIGKILL it (and its jobs) once its first job has started, as a power cut would."""
    run = subprocess.Popen(
        command, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.monotonic() + 120
    while not list((tmp_path / "logs").glob("*/*.log")) and time.monotonic() < deadline and run.poll() is None:
        time.sleep(0.2)
    assert run.poll() is None, "the run ended before it could be killed"
    os.killpg(run.pid, signal.SIGKILL)
    run.wait()


@pytest.fixture(scope="module")
def hostile_run(make_session, tmp_path_factory):
    """The raw folder, its snapshot before, the killed run, the rerun the Makefile's `report` target does."""
    tmp_path = tmp_path_factory.mktemp("hostile")
    raw, outside = tmp_path / "raw", tmp_path / "outside"
    outside.mkdir()
    good = make_session("lab", 3, poses=6, frames=2)
    build_raw(raw, outside, good, make_session("lab", 3, poses=6, frames=2, upside_down_poses=6))
    before = snapshot(raw)
    command = snakemake_command(tmp_path, *targets(tmp_path))
    killed_on_the_way(command, tmp_path)
    stale = sorted(p.name for p in (ROOT / ".snakemake" / "locks").glob("*"))
    unlock = subprocess.run(
        [sys.executable, "-m", "spotcal.runlock", SNAKEMAKE, "--unlock"], cwd=ROOT, capture_output=True, text=True
    )
    started = time.monotonic()
    run = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=900)
    print(f"hostile run: {time.monotonic() - started:.0f} s")
    return {"tmp": tmp_path, "before": before, "after": snapshot(raw), "run": run, "stale": stale, "unlock": unlock}


def results(hostile_run) -> Path:
    return hostile_run["tmp"] / "results"


@pytest.mark.slow
def test_a_killed_run_is_rerun_without_unlocking_by_hand(hostile_run):
    assert hostile_run["stale"], "the killed run left no Snakemake lock: the rerun proved nothing"
    assert hostile_run["unlock"].returncode == 0, hostile_run["unlock"].stderr
    run = hostile_run["run"]
    assert "LockException" not in run.stderr and "Directory cannot be locked" not in run.stderr
    assert run.returncode != 0  # the broken sessions' jobs failed; the run itself went through


@pytest.mark.slow
@pytest.mark.parametrize("case", [*CASES, UPSIDE_DOWN], ids=lambda c: c.name)
def test_a_hostile_session_leaves_its_problem_and_an_index_row(hostile_run, case):
    root = "results" if case.file.startswith("results/") else "raw"
    expected = (hostile_run["tmp"] / root / case.session / case.file.removeprefix("results/")).as_posix()
    problems = read_problems(results(hostile_run) / case.session / "problems.csv")
    match = [
        p
        for p in problems
        if (p.file, p.row, p.stage) == (expected, case.row, case.stage) and re.search(case.message, p.message)
    ]
    assert match, f"{case}: got {problems}"
    assert not [p for p in problems if "a bug" in p.message], problems  # the input is at fault, and named
    index = (results(hostile_run) / "index.html").read_text()
    row = index[index.index(f'<tr id="session-{case.session}">') :].split("</tr>")[0]
    if case.session in GOES_ON:
        assert 'data-status="failed"' not in row, row
    else:
        assert 'data-status="failed"' in row and html.escape(match[0].message) in row, row


@pytest.mark.slow
def test_the_good_and_the_measured_truth_sessions_are_calibrated_beside_them(hostile_run):
    for name in CALIBRATED:
        assert (results(hostile_run) / name / "calibration.json").is_file(), name
        assert read_problems(results(hostile_run) / name / "problems.csv") == []
    assert (results(hostile_run) / "good" / "report.html").is_file()
    assert (results(hostile_run) / "good_board" / "report.html").is_file()  # beside the board cases
    assert 'href="good/report.html"' in (results(hostile_run) / "index.html").read_text()


@pytest.mark.slow
def test_a_measured_camera_in_base_alone_gives_the_accuracy_of_the_answer(hostile_run):
    accuracy = json.loads((results(hostile_run) / "measured" / "calibration.json").read_text())["accuracy"]
    recommended = accuracy["methods"][accuracy["method"]]
    assert 0 < recommended["translation_error_mm"] < 20 and "recommended_error_in_sigma" in accuracy
    assert "ideal" not in accuracy  # the bounds need the true dots and arm poses
    full = json.loads((results(hostile_run) / "good" / "calibration.json").read_text())["accuracy"]
    assert "ideal" in full and full["methods"] == accuracy["methods"]  # same frames, same answer, same errors
    frames_case = results(hostile_run) / "frames" / "calibration.json"  # truth.yaml a FIFO: no truth
    assert not frames_case.exists() or "accuracy" not in json.loads(frames_case.read_text())


@pytest.mark.slow
def test_a_name_read_from_a_session_makes_no_results_folder(hostile_run):
    assert not (results(hostile_run) / "nowhere").exists()
    assert {p.name for p in results(hostile_run).iterdir() if p.is_dir()} <= {c.session for c in CASES} | {
        *CALIBRATED,
        UPSIDE_DOWN.session,
    }


@pytest.mark.slow
def test_folders_skipped_for_their_name_are_on_the_index_with_why(hostile_run):
    index = (results(hostile_run) / "index.html").read_text()
    for name, why in SKIPPED.items():
        row = index[index.index(f"<li>{html.escape(name)}: not analysed: ") :].split("</li>")[0]
        assert why in row.replace("&#x27;", "'"), row


@pytest.mark.slow
def test_the_run_says_which_jobs_failed_without_a_traceback(hostile_run):
    run = hostile_run["run"]
    assert "Error in rule detect" in run.stderr and "session=broken" in run.stderr
    assert "Traceback" not in run.stderr
    index = (results(hostile_run) / "index.html").read_text()
    assert "broken/poses.csv</code>, row 4" in index
    assert "column &#x27;q3&#x27; is &#x27;twelve&#x27;, not a finite number" in index


@pytest.mark.slow
def test_the_raw_folder_is_byte_identical_afterwards(hostile_run):
    assert hostile_run["after"] == hostile_run["before"]
    assert len(hostile_run["before"]) > 100  # every session's files were hashed, frames included


def test_there_are_at_least_twenty_five_new_cases():
    assert len(CASES) + 1 + len(SKIPPED) >= 25 and len({c.name for c in CASES}) == len(CASES)


def test_a_second_run_through_a_symlinked_results_folder_is_refused(tmp_path, make_session):
    raw = tmp_path / "raw"
    shutil.copytree(make_session("lab", 3, poses=6, frames=2), raw / "good")
    (tmp_path / "results").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "results")
    held = lock_results(tmp_path / "results")  # a run on the folder by its real path is going on
    try:
        command = snakemake_command(tmp_path)
        command[command.index(f"results_dir={tmp_path / 'results'}")] = f"results_dir={tmp_path / 'link'}"
        run = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=300)
    finally:
        os.close(held)
    assert run.returncode != 0
    message = " ".join(run.stderr.split())
    assert f"results folder {(tmp_path / 'results').resolve()} (reached as {tmp_path / 'link'}) is in use by" in message
    assert not (tmp_path / "logs").exists()  # no job ran
