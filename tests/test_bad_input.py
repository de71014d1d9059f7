"""Bad input gets a clear message naming the file and row (issue 7, "Must show": the table).

Every case breaks one thing in a small valid session and states the problems.csv row it must
produce: the file blamed, the row (of poses.csv from 1, of a YAML/cfg file: its line), and the
message. Each runs through the stage entry points the workflow runs (`detect`, then `calibrate`),
so a check a stage skips or words differently fails here.
"""

import json
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pytest

from fixtures.files import edit_csv, edit_yaml
from fixtures.small import write_session, write_small_session
from spotcal.calibrate.observations import CENTRE_M, CENTRE_PX, DOT_M, DOT_PX, first_effector_per_pose
from spotcal.calibrate.refine import points_in_parent, project
from spotcal.calibrate.stage import calibrate
from spotcal.core.transforms import Transform
from spotcal.detect.points import dots_as_points
from spotcal.detect.stage import detect
from spotcal.paths import rule_files
from spotcal.problems import EXIT_BAD_INPUT, read_problems
from spotcal.session.load import load_session
from spotcal.thesis.stage import thesis_analysis


def image(folder, row, data):
    (folder / f"frames/{row - 1:04d}.png").write_bytes(data)


def png(width, height, channels=3):
    return cv2.imencode(".png", np.full((height, width, channels), 90, np.uint8))[1].tobytes()


def jpeg(width, height):
    noise = np.random.default_rng(0).integers(0, 255, (height, width, 3), dtype=np.uint8)
    return cv2.imencode(".jpg", noise)[1].tobytes()


def truncate(folder, row):
    path = folder / f"frames/{row - 1:04d}.png"
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def keep_poses(folder, poses):
    table = pd.read_csv(folder / "poses.csv", dtype=str)
    table[table["pose"].astype(int).isin(poses)].to_csv(folder / "poses.csv", index=False)


def collinear_poses(folder):
    table = pd.read_csv(folder / "poses.csv")
    table[["x", "y", "z", "qx", "qy", "qz", "qw"]] = [0, 0, 0, 0, 0, 0, 1.0]
    table["x"] = table["pose"] * 0.1
    table.to_csv(folder / "poses.csv", index=False)


def joints_without_robot(folder):
    table = pd.read_csv(folder / "poses.csv")
    table.drop(columns=["x", "y", "z", "qx", "qy", "qz", "qw"]).assign(**{f"q{j}": 0.1 for j in range(1, 7)}).to_csv(
        folder / "poses.csv", index=False
    )


def five_joints_for_six(folder):
    joints_without_robot(folder)
    pd.read_csv(folder / "poses.csv").drop(columns=["q6"]).to_csv(folder / "poses.csv", index=False)
    (folder / "session.yaml").write_text((folder / "session.yaml").read_text() + "robot: {urdf: irp6p}\n")


def spots(text):
    return lambda folder: (folder / "spots.cfg").write_text(text)


S, P, C = "session.yaml", "poses.csv", "spots.cfg"
BOOTSTRAP = 5  # calibrate's bootstrap samples: the cases check inputs, not the 1-sigma
# id, how to break the session, (file blamed, row, message regex, whether the stage must stop)
CASES = [
    (
        "corrupt-image",
        lambda f: image(f, 3, b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 4),
        (
            P,
            3,
            r"frame 2 \(frames/0002.png\): the image cannot be read \(unreadable: not a readable PNG or JPEG",
            False,
        ),
    ),
    ("truncated-image", lambda f: truncate(f, 4), (P, 4, r"unreadable: truncated PNG file \(no end marker\)", False)),
    (
        "truncated-jpeg",
        lambda f: image(f, 6, jpeg(64, 48)[:-300]),
        (P, 6, r"unreadable: truncated JPEG file \(no end marker\)", False),
    ),
    (
        "missing-frame-file",
        lambda f: (f / "frames/0000.png").unlink(),
        (P, 1, r"frame 0 \(frames/0000.png\): the image cannot be read \(unreadable: image file not found\)", False),
    ),
    (
        "wrong-image-size",
        lambda f: image(f, 2, png(32, 24)),
        (P, 2, r"wrong_size: image is 32x24, session.yaml camera is 64x48", False),
    ),
    (
        "grey-image",
        lambda f: image(f, 5, png(64, 48, 1)),
        (P, 5, r"unreadable: not an 8-bit colour image \(mode L\)", False),
    ),
    (
        "poses-is-a-folder",
        lambda f: ((f / P).unlink(), (f / P).mkdir()),
        (P, None, r"is a folder, not a regular file", True),
    ),
    (
        "empty-poses",
        lambda f: (f / P).write_text(""),
        (P, None, r"empty file: expected a header 'frame,pose,file,...'", True),
    ),
    (
        "header-only-poses",
        lambda f: (f / P).write_text("frame,pose,file,x,y,z,qx,qy,qz,qw\n"),
        (P, None, r"no frames listed", True),
    ),
    (
        "malformed-poses",
        lambda f: (f / P).write_text("frame,pose,file\n0,0,a.png\n1,0,b.png,7,8\n"),
        (P, None, r"malformed CSV \(Error tokenizing data.*line 3", True),
    ),
    (
        "missing-column",
        lambda f: (f / P).write_text("frame,file\n0,frames/0000.png\n"),
        (P, None, r"missing column\(s\) pose; header is frame, file", True),
    ),
    (
        "nan-in-pose",
        lambda f: edit_csv(f, 3, "y", "nan"),
        (P, 3, r"column 'y' is empty or NaN, not a finite number", True),
    ),
    ("inf-in-pose", lambda f: edit_csv(f, 6, "qz", "-inf"), (P, 6, r"column 'qz' is -inf, not a finite number", True)),
    (
        "decimal-comma-in-pose",
        lambda f: edit_csv(f, 2, "x", "1,5"),
        (P, 2, r"column 'x' is '1,5', not a finite number", True),
    ),
    (
        "text-in-static-height",
        lambda f: pd.read_csv(f / P).assign(height=["0.02"] * 9 + ["2 cm?"]).to_csv(f / P, index=False),
        (P, 10, r"column 'height' is '2 cm\?', not a finite number", True),
    ),
    (
        "non-unit-quaternion",
        lambda f: edit_csv(f, 7, "qw", "3.5"),
        (P, 7, r"quaternion \(qx,qy,qz,qw\) has norm \d+\.\d+, not 1", True),
    ),
    ("duplicate-frame-id", lambda f: edit_csv(f, 5, "frame", "1"), (P, 5, r"duplicate frame id 1", True)),
    (
        "fractional-frame-id",
        lambda f: edit_csv(f, 2, "frame", "1.5"),
        (P, 2, r"column 'frame' must be a whole number, got 1.5", True),
    ),
    (
        "file-outside-session",
        lambda f: edit_csv(f, 4, "file", "../../etc/passwd"),
        (P, 4, r"file '../../etc/passwd' lies outside the session folder", True),
    ),
    (
        "half-a-pose",
        lambda f: pd.read_csv(f / P).drop(columns=["qw"]).to_csv(f / P, index=False),
        (P, None, r"pose columns x, y, z, qx, qy, qz without qw", True),
    ),
    (
        "joints-without-robot",
        joints_without_robot,
        (P, None, r"joint columns q1, q2, q3, q4, q5, q6 but session.yaml has no 'robot: \{urdf: ...\}'", True),
    ),
    ("joints-wrong-count", five_joints_for_six, (P, None, r"5 joint columns but irp6p.urdf has 6 joints", True)),
    (
        "unknown-format",
        lambda f: edit_yaml(f, "format: spotcal-session/1", "format: spotcal-session/3"),
        (
            S,
            None,
            r"unknown format 'spotcal-session/3'; this version reads 'spotcal-session/1' and 'spotcal-session/2'",
            True,
        ),
    ),
    (
        "broken-yaml",
        lambda f: (f / S).write_text("format: spotcal-session/1\ncamera: {width: 64\nplate: [\n"),
        (S, 3, r"not valid YAML", True),
    ),
    (
        "yaml-not-a-mapping",
        lambda f: (f / S).write_text("- format\n- spotcal-session/1\n"),
        (S, None, r"expected a mapping", True),
    ),
    (
        "yaml-bad-date",
        lambda f: (f / S).write_text("format: spotcal-session/1\ndescription: 2009-13-45\n"),
        (S, None, r"not valid YAML \(month must be in 1..12\)", True),
    ),
    (
        "yaml-unknown-key",
        lambda f: edit_yaml(f, "kind: calibration", "kind: calibration\nexposure: 3"),
        (S, None, r"\(top level\): Additional properties are not allowed \('exposure' was unexpected\)", True),
    ),
    (
        "yaml-wrong-type",
        lambda f: edit_yaml(f, "max_count: 50", "max_count: many"),
        (S, None, r"detection/max_count: 'many' is not of type 'integer'", True),
    ),
    (
        "sizes-inverted",
        lambda f: edit_yaml(f, "max_size: 900", "max_size: 10"),
        (S, None, r"detection: min_size 20 > max_size 10", True),
    ),
    (
        "hue-out-of-range",
        lambda f: edit_yaml(f, "h: [60, 120]", "h: [60, 400]"),
        (S, None, r"detection/green/h: 60..400 outside 0..360", True),
    ),
    (
        "saturation-wraps",
        lambda f: edit_yaml(f, "s: [40, 200]", "s: [200, 40]"),
        (S, None, r"detection/green/s: min 200 > max 40 \(only hue may wrap\)", True),
    ),
    (
        "pic-count-over-max-pic",
        lambda f: edit_yaml(f, "max_pic: 40", "max_pic: 4"),
        (S, None, r"capture: pic_count 5 > max_pic 4: no pose could ever finish", True),
    ),
    (
        "principal-point-outside",
        lambda f: edit_yaml(f, "cx: 31.5", "cx: 310.5"),
        (S, None, r"camera: principal point \(cx, cy\) lies outside the image", True),
    ),
    (
        "infinite-focal-length",
        lambda f: edit_yaml(f, "fx: 80.0", "fx: .inf"),
        (S, None, r"camera/fx: inf is not a finite number", True),
    ),
    ("legacy-junk-line", spots("# FraDIA\nhello world\n"), (C, 2, r"expected key=value, got 'hello world'", True)),
    (
        "legacy-unknown-key",
        spots("hz_min=70\nexposure=3\n"),
        (C, 2, r"unknown key 'exposure'; known keys: hz_min, hz_max", True),
    ),
    ("legacy-not-a-number", spots("\na=seven cm\n"), (C, 2, r"a: 'seven cm' is not a number", True)),
    (
        "legacy-impossible-value",
        spots("sz_max=300\n"),
        (C, 1, r"sz_max=300 is above its largest possible value 255", True),
    ),
    (
        "legacy-inverted-box",
        spots("vz_min=200\nvz_max=100\n"),
        (C, 2, r"vz_min 200 > vz_max 100: the box passes nothing", True),
    ),
    ("legacy-two-keys-a-line", spots("hz_min=70  hz_max=112\n"), (C, 1, r"one key=value per line", True)),
    ("legacy-repeated-key", spots("a=7\n#\na=8\n"), (C, 3, r"'a' set again \(first on line 1\)", True)),
    ("legacy-fraction-count", spots("max_count=99.5\n"), (C, 1, r"max_count must be a whole number, got 99.5", True)),
    (
        "fewer-than-4-poses",
        lambda f: keep_poses(f, [0, 2, 4]),
        (P, None, r"only 3 usable pose\(s\); calibration needs at least 4 \(thesis §4.1\)", True),
    ),
    (
        "collinear-centres",
        collinear_poses,
        (P, None, r"the 5 plate centres are nearly collinear \(rms distance from their best-fit line 0.0 mm", True),
    ),
]


def stopped(stage, *args, **options):
    """Run a stage entry point; its exit code when the guard stopped it, else None."""
    try:
        stage(*args, **options)
    except SystemExit as stop:
        return stop.code
    return None


CAMERA_IN_BASE = Transform.from_matrix(
    [[1.0, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 4.5], [0, 0, 0, 1]], "camera", "base"
)  # 4.5 m up, looking down (from 5 m on the calibrate stage refuses a camera: farther than any lab)


def plate_where_the_arm_puts_it(folder, results, named_rows):
    """frames.csv and pose_positions.csv as detect and localise would write them had the blank
    frames shown the plate where each pose's first arm reading (what calibrate uses) puts it.

    Pixels get 0.05 px of noise; frames the detect stage recorded as bad input stay as it left them.
    """
    session = load_session(folder)
    effector = first_effector_per_pose(session)
    frames = pd.read_csv(results / "frames.csv")
    rows = pd.Series(range(1, len(session.frames) + 1), index=session.frames["frame"])
    shown = ~rows.reindex(frames["frame"]).isin(named_rows).to_numpy()
    effector_in_base, plate_in_effector = (
        np.stack([effector[p] for p in frames["pose"]]),
        session.plate.in_effector.matrix,
    )
    dots = points_in_parent(effector_in_base, plate_in_effector, session.plate.dots_in_plate_m)
    centres = (effector_in_base @ plate_in_effector)[:, None, :3, 3]
    points = np.concatenate([dots, centres], axis=1).reshape(-1, 3)  # dots 1-4, then the centre
    pixels = project(CAMERA_IN_BASE.matrix, points, session.camera).reshape(len(frames), 10)
    frames[DOT_PX + CENTRE_PX] = frames[DOT_PX + CENTRE_PX].astype(float)
    frames.loc[shown, DOT_PX + CENTRE_PX] = (pixels + np.random.default_rng(1).normal(0, 0.05, pixels.shape))[shown]
    frames.loc[shown, ["status", "size1", "size2", "size3", "size4"]] = ["ok", 30, 30, 30, 30]
    frames.to_csv(results / "frames.csv", index=False)
    in_camera = CAMERA_IN_BASE.inverse().apply(points).reshape(len(frames), 15)
    located = pd.DataFrame(in_camera, columns=DOT_M + CENTRE_M).assign(pose=frames["pose"])
    located[shown].groupby("pose").mean().reset_index().to_csv(results / "pose_positions.csv", index=False)


def problems_of(folder: Path, tmp_path: Path):
    """Run the stages as the workflow does: (exit code of the stage that stopped or None, problems.csv rows).

    detect runs on the session itself; a calibration session it lets through then goes to
    calibrate, on what detect would have found had the blank frames shown the plate.
    """
    results = tmp_path / "results"
    code = stopped(detect, **{**rule_files("detect", folder, results), "figures": None})
    if code is None and load_session(folder).kind == "calibration":
        named = {p.row for p in read_problems(results / "problems.csv")}
        plate_where_the_arm_puts_it(folder, results, named)
        dots_as_points(pd.read_csv(results / "frames.csv")).to_csv(results / "points.csv", index=False)
        files = {**rule_files("calibrate", folder, results), "figures": None}
        code = stopped(calibrate, **files, bootstrap=BOOTSTRAP)
    return code, read_problems(results / "problems.csv")


def test_the_small_session_itself_has_no_problems(tmp_path):
    write_small_session(tmp_path / "s")
    assert problems_of(tmp_path / "s", tmp_path) == (None, [])
    found = json.loads((tmp_path / "results" / "calibration.json").read_text())["camera_in_base"]
    dt_m, da_deg = Transform.from_matrix(found, "camera", "base").distance_to(CAMERA_IN_BASE)
    assert dt_m < 0.15 and da_deg < 2  # calibrate ran to the end on consistent data (1 px is ~6 cm at 4.5 m)


@pytest.mark.parametrize("breakage, expected", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_gets_a_clear_message_naming_file_and_row(tmp_path, breakage, expected):
    folder = tmp_path / "s"
    write_small_session(folder)
    breakage(folder)
    code, problems = problems_of(folder, tmp_path)
    file, row, message, stops = expected
    assert len(problems) >= 1 and code in (None, EXIT_BAD_INPUT)
    match = [
        p
        for p in problems
        if p.file == (folder / file).as_posix() and p.row == row and pd.Series([p.message]).str.contains(message).all()
    ]
    assert match, f"expected {expected}, got {problems}"
    assert code == (EXIT_BAD_INPUT if stops else None)  # unusable frames alone do not stop the stages


def test_a_dot_search_with_another_sessions_calibration_is_refused(tmp_path):
    folder = tmp_path / "d"
    session = write_small_session(folder)
    write_session(folder, replace(session, kind="static", effector_in_base=None, calibration="lab"))
    (tmp_path / "calibration.json").write_text(json.dumps({"session": "other"}))
    files = {name: tmp_path / f"{name}.csv" for name in ("frames", "positions", "pose_positions")}
    code = stopped(
        thesis_analysis,
        session_yaml=folder / "session.yaml",
        **files,
        figures=tmp_path / "thesis_figures.json",
        named_calibration=tmp_path / "calibration.json",
    )
    [problem] = read_problems(tmp_path / "problems.csv")
    assert code == EXIT_BAD_INPUT and problem.file == (tmp_path / "calibration.json").as_posix()
    assert problem.message == "is the calibration of 'other', but session.yaml names 'lab'"


def test_a_rendered_upside_down_plate_reaches_problems_csv_through_the_detect_stage(make_session, tmp_path):
    from spotcal.session.truth import load_truth

    folder = make_session("lab", 34, upside_down_poses=2, poses=8, frames=2)  # the session test_detect_sim uses
    frames, _ = detect(**{**rule_files("detect", folder, tmp_path), "figures": None})
    turned = {pose for pose, truth in load_truth(folder).poses.items() if truth.upside_down}
    flagged = frames.index[frames["status"] == "upside_down"]
    problems = read_problems(tmp_path / "problems.csv")
    assert turned and set(frames.loc[flagged, "pose"]) == turned
    assert [p.row for p in problems] == [i + 1 for i in flagged]
    assert all("appears upside down" in p.message and p.file.endswith("lab/poses.csv") for p in problems)


def test_there_are_at_least_fifteen_cases():
    assert len(CASES) >= 15 and len({c[0] for c in CASES}) == len(CASES)
