"""``spotcal import`` (issue 16 item 2): a robot controller's pose file and a folder of images into a
session that loads and calibrates exactly as the same session written by hand."""

import shutil

import cv2
import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from fixtures.real import kuka2_import_arguments, kuka2_session, real_dataset
from fixtures.small import SMALL_CAMERA
from fixtures.stages import calibrate_session
from spotcal.cli import main
from spotcal.core.errors import SessionError
from spotcal.core.rotations import CONVENTIONS, from_matrices
from spotcal.core.transforms import Transform
from spotcal.problems import EXIT_BAD_INPUT
from spotcal.session.controller import MATRIX, PoseFormat, read_poses, recorded_format, rotation_names, written
from spotcal.session.importer import REPORT, new_session
from spotcal.session.load import load_session

SEED = 16


@pytest.fixture(scope="module")
def lab(make_session):
    return make_session("lab", SEED, poses=6, frames=2)


def kuka_text(session) -> str:
    """Each pose's robot reading as a KUKA controller lists it: X Y Z in mm, A B C in degrees."""
    first = session.frames.groupby("pose").head(1).index
    lines = ["; poses of the lab session, as KRL's $POS_ACT", ";  X  Y  Z  A  B  C"]
    for i in first:
        pose = session.effector_in_base[i]
        angles = from_matrices(pose.rotation, "kuka-abc")[0]
        lines.append(" ".join([*(f"{v:.6f}" for v in pose.translation_m * 1e3), *(f"{v:.9f}" for v in angles)]))
    return "\n".join(lines) + "\n"


def test_kuka_abc_in_mm_and_a_folder_of_images_give_the_same_camera_in_base_as_the_session_itself(lab, tmp_path):
    session = load_session(lab)
    (tmp_path / "poses.txt").write_text(kuka_text(session))
    images = tmp_path / "images"
    images.mkdir()
    for i, name in enumerate(session.frames["file"]):  # img_10 sorts after img_9: name order is natural
        shutil.copyfile(lab / name, images / f"img_{i}.png")
    imported = tmp_path / "raw" / "lab"
    args = ["--poses", str(tmp_path / "poses.txt"), "--images", str(images), "--units", "mm"]
    args += ["--rotation", "kuka-abc", "--columns", "x y z a b c", "--frames-per-pose", "2"]
    assert main(["import", str(imported), *args, "--settings", str(lab / "session.yaml")]) == 0

    again = load_session(imported)
    assert again.poses == session.poses and again.camera == session.camera
    hand = calibrate_session(lab, tmp_path / "results" / "hand")
    ours = calibrate_session(imported, tmp_path / "results" / "imported")
    dt_m, da_deg = (Transform.from_matrix(c["camera_in_base"], "camera", "base") for c in (ours, hand))
    distance_m, angle_deg = dt_m.distance_to(da_deg)
    # the text keeps 1e-9 m and 1e-9 deg, poses.csv 10 significant digits: far below 1 µm and 1 µrad
    assert distance_m <= 1e-6 and np.radians(angle_deg) <= 1e-6
    assert ours["frames"] == hand["frames"]


@pytest.fixture
def poses():
    rng = np.random.default_rng(3)
    rotations = Rotation.random(4, random_state=5).as_matrix()
    return [Transform.from_rotation_translation(r, rng.uniform(-1, 1, 3), "effector", "base") for r in rotations]


def write_images(folder, count, size=(SMALL_CAMERA.width, SMALL_CAMERA.height), name="f{}.png"):
    folder.mkdir(parents=True, exist_ok=True)
    for i in range(count):
        cv2.imwrite(str(folder / name.format(i)), np.full((size[1], size[0], 3), 40 * i % 255, np.uint8))
    return folder


def pose_text(poses, convention, units="m", pose_is="effector_in_base", header=True, sep=",") -> str:
    rows = []
    for pose in poses:
        pose = pose if pose_is == "effector_in_base" else pose.inverse()
        xyz = pose.translation_m * (1e3 if units == "mm" else 1)
        rows.append(sep.join(f"{v:.12g}" for v in [*xyz, *from_matrices(pose.rotation, convention)[0]]))
    names = ["X", "Y", "Z", *(n.upper() for n, _ in rotation_names(convention))]
    return "\n".join(([sep.join(names)] if header else []) + rows) + "\n"


@pytest.mark.parametrize("convention", CONVENTIONS)
@pytest.mark.parametrize("units, pose_is", [("m", "effector_in_base"), ("mm", "base_in_effector")])
def test_every_convention_unit_and_direction_reads_back_the_poses(tmp_path, poses, convention, units, pose_is):
    (tmp_path / "p.csv").write_text(pose_text(poses, convention, units, pose_is))
    got = read_poses(tmp_path / "p.csv", PoseFormat(units, convention, pose_is)).effector_in_base
    for a, b in zip(got, poses):
        dt_m, da_deg = a.distance_to(b)
        assert dt_m < 1e-9 and da_deg < 1e-8


@pytest.mark.parametrize("convention", [*CONVENTIONS, *MATRIX])
@pytest.mark.parametrize("units, pose_is", [("m", "effector_in_base"), ("mm", "base_in_effector")])
def test_a_pose_written_as_the_controller_writes_it_reads_back(tmp_path, poses, convention, units, pose_is):
    """plan.csv's controller columns (`controller.written`) are a line the importer reads as the pose."""
    fmt = PoseFormat(units, convention, pose_is)
    lines = []
    for pose in poses:
        got = written(pose, fmt)
        xyz = [got[f"controller_{a}_{units}"] for a in "xyz"]
        if convention in MATRIX:
            block = np.array([[got[f"controller_m{r}{c}"] for c in range(3)] for r in range(3)])
            matrix = np.c_[block, xyz]
            lines.append(" ".join(f"{v:.15g}" for v in (matrix if convention == "matrix" else matrix.T).ravel()))
        else:
            lines.append(
                " ".join(f"{v:.15g}" for v in [*xyz, *(got[f"controller_{n}"] for _, n in rotation_names(convention))])
            )
    header = [] if convention in MATRIX else ["x y z " + " ".join(n for _, n in rotation_names(convention))]
    (tmp_path / "p.txt").write_text("\n".join(header + lines) + "\n")
    for a, b in zip(read_poses(tmp_path / "p.txt", fmt).effector_in_base, poses):
        dt_m, da_deg = a.distance_to(b)
        assert dt_m < 1e-9 and da_deg < 1e-8


def test_known_values_kuka_abc_abb_quaternion_w_first_and_ur_rotation_vector(tmp_path):
    # KUKA A 90 turns x onto y; ABB's robtarget writes [x,y,z],[q1..q4] with q1 = w; UR: 90° about z
    text = {
        "kuka-abc": "100 0 0 90 0 0\n",
        "quat-wxyz": "[[100,0,0],[0.7071067811865476,0,0,0.7071067811865476],[0,0,0,0],["
        + ",".join(["9E+09"] * 6)
        + "]]\n",
        "rotvec": "100, 0, 0, 0, 0, 1.5707963267948966\n",
    }
    columns = {
        "kuka-abc": "x y z a b c",
        "quat-wxyz": "x y z qw qx qy qz" + " -" * 10,
        "rotvec": "x y z rx ry rz",
    }
    for convention, line in text.items():
        (tmp_path / "p.txt").write_text(line)
        fmt = PoseFormat("mm", convention, columns=tuple(columns[convention].split()))
        pose = read_poses(tmp_path / "p.txt", fmt).effector_in_base[0]
        assert np.allclose(pose.translation_m, [0.1, 0, 0])
        assert np.allclose(pose.rotation @ [1, 0, 0], [0, 1, 0]), convention


def run_import(tmp_path, text, *extra, images=4, settings=True):
    (tmp_path / "poses.txt").write_text(text)
    folder = tmp_path / "images"
    if not folder.exists():
        write_images(folder, images)
    template = tmp_path / "template.yaml"
    camera = {**vars(SMALL_CAMERA), "dist": list(SMALL_CAMERA.dist)}
    template.write_text(yaml.safe_dump({"format": "spotcal-session/1", "camera": camera}))
    args = ["import", str(tmp_path / "raw" / "s1"), "--poses", str(tmp_path / "poses.txt"), "--images", str(folder)]
    return main([*args, *(["--settings", str(template)] if settings else []), *extra])


BASIC = ["--units", "m", "--rotation", "rotvec"]


def test_without_settings_the_session_has_the_thesis_plate_and_no_camera_and_the_report_says_so(tmp_path, poses):
    assert run_import(tmp_path, pose_text(poses, "rotvec"), *BASIC, settings=False) == 0
    folder = tmp_path / "raw" / "s1"
    document = yaml.safe_load((folder / "session.yaml").read_text())
    assert "camera" not in document and document["plate"]["side"] == 0.07
    assert "no camera block" in (folder / REPORT).read_text()
    assert len(load_session(folder).effector_in_base) == 4


def test_a_board_session_without_camera_is_told_its_camera_is_estimated_not_the_thesis_one(tmp_path, poses):
    template = tmp_path / "board.yaml"
    board = {"type": "chessboard", "pattern": [9, 6], "square": 0.025}
    template.write_text(yaml.safe_dump({"format": "spotcal-session/2", "target": board}))
    (tmp_path / "poses.txt").write_text(pose_text(poses, "rotvec"))
    write_images(tmp_path / "images", 4)
    folder = tmp_path / "raw" / "s1"
    args = ["--poses", str(tmp_path / "poses.txt"), "--images", str(tmp_path / "images"), "--settings", str(template)]
    assert main(["import", str(folder), *args, *BASIC]) == 0
    report = (folder / REPORT).read_text()
    assert "estimates it from the board views" in report and "thesis camera" not in report


def test_lines_with_the_same_reading_are_one_pose_and_the_file_column_names_the_images(tmp_path, poses):
    text = pose_text([poses[0], poses[0], poses[1], poses[1]], "rotvec", header=False, sep=" ").splitlines()
    named = [f"{line} f{3 - i}.png" for i, line in enumerate(text)]
    assert run_import(tmp_path, "\n".join(named) + "\n", *BASIC, "--columns", "x,y,z,rx,ry,rz,file") == 0
    session = load_session(tmp_path / "raw" / "s1")
    assert session.frames["pose"].tolist() == [0, 0, 1, 1]
    assert session.frames["file"].tolist() == [f"frames/f{i}.png" for i in (3, 2, 1, 0)]
    assert "lines 1, 2" in (tmp_path / "raw" / "s1" / REPORT).read_text()


def test_images_of_the_wrong_size_are_listed_in_the_report(tmp_path, poses):
    write_images(tmp_path / "images", 3)
    write_images(tmp_path / "images", 1, size=(32, 32), name="z{}.png")
    assert run_import(tmp_path, pose_text(poses, "rotvec"), *BASIC) == 0
    assert "z0.png): wrong_size" in (tmp_path / "raw" / "s1" / REPORT).read_text()


GOOD = "x,y,z,rx,ry,rz\n0.5,0,0.3,0,0,0\n0.6,0,0.3,0,0,0.1\n0.7,0,0.3,0,0,0.2\n0.8,0,0.3,0,0,0.3\n"
BAD_INPUT = {
    "a value that is not a number": (GOOD.replace("0.7,", "0.7q,"), BASIC, "poses.txt, row 4", "'0.7q'"),
    "a value missing": (GOOD.replace("0.6,0,", "0.6,"), BASIC, "row 3", "5 values, expected 6"),
    "a non-finite value": (GOOD.replace("0.8,", "nan,"), BASIC, "row 5", "not a finite number"),
    "a header without the rotation": (GOOD.replace("rz", "w"), BASIC, "row 1", "no column rz"),
    "a quaternion that is not unit": (
        "x y z qx qy qz qw\n0 0 0 0 0 0 1\n0 0 0 0.5 0 0 0.5\n0 0 0 0 0 0 1\n0 0 0 0 0 0 1\n",
        ["--units", "m", "--rotation", "quat-xyzw"],
        "row 3",
        "norm 0.707107",
    ),
    "more images than poses": (GOOD, [*BASIC, "--frames-per-pose", "2"], "images", "4 images"),
    "an image outside the images folder": (
        "x y z rx ry rz file\n0 0 0 0 0 0 f0.png\n0 0 0 0 0 0 ../poses.txt\n",
        BASIC,
        "row 3",
        "image '../poses.txt' not found in",
    ),
    "a pose column whose lines disagree": (
        "x,y,z,rx,ry,rz,pose,file\n0.5,0,0.3,0,0,0,1,f0.png\n0.6,0,0.3,0,0,0.1,1,f1.png\n",
        BASIC,
        "row 3",
        "pose 1: the reading differs from line 2",
    ),
}


@pytest.mark.parametrize("case", BAD_INPUT, ids=list(BAD_INPUT))
def test_bad_input_is_named_with_file_and_line_and_leaves_no_folder(tmp_path, capsys, case):
    text, args, where, what = BAD_INPUT[case]
    assert run_import(tmp_path, text, *args) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert where in err and what in err and "Traceback" not in err, err
    assert not (tmp_path / "raw").exists() or not any((tmp_path / "raw").iterdir())  # nor a hidden half-built one


def test_a_bad_template_setting_is_named_in_the_template_and_an_existing_session_is_never_overwritten(tmp_path):
    (tmp_path / "bad.yaml").write_text("format: spotcal-session/1\ndetection: {min_size: 900, max_size: 20}\n")
    assert run_import(tmp_path, GOOD, *BASIC, "--settings", str(tmp_path / "bad.yaml")) == EXIT_BAD_INPUT
    assert not (tmp_path / "raw" / "s1").exists() and not list((tmp_path / "raw").iterdir())
    assert run_import(tmp_path, GOOD, *BASIC) == 0
    before = (tmp_path / "raw" / "s1" / "poses.csv").read_bytes()
    with pytest.raises(SessionError, match="not empty"):
        with new_session(tmp_path / "raw" / "s1"):
            pass
    assert (tmp_path / "raw" / "s1" / "poses.csv").read_bytes() == before


# --rotation matrix, matrix-colmajor (issue 28 item 1): a whole pose per line, 12 or 16 numbers


def matrix_text(poses, colmajor=False, count=16, units="m") -> str:
    """Each pose's 4x4 (translation in ``units``) as one line of ``count`` numbers, row by row or column by column."""
    rows = []
    for pose in poses:
        matrix = pose.matrix.copy()
        matrix[:3, 3] *= 1e3 if units == "mm" else 1
        written = (matrix.T if colmajor else matrix).ravel()
        if count == 12:  # without the last row: the first 12 of row-major, all but every 4th of column-major
            written = matrix[:3].T.ravel() if colmajor else matrix[:3].ravel()
        rows.append("\t".join(f"{v:.12g}" for v in written))
    return "\n".join(rows) + "\n"


@pytest.mark.parametrize("rotation", ["matrix", "matrix-colmajor"])
@pytest.mark.parametrize("count", [12, 16])
@pytest.mark.parametrize("units, pose_is", [("m", "effector_in_base"), ("mm", "base_in_effector")])
def test_a_matrix_per_line_row_or_column_major_12_or_16_numbers_reads_back_the_poses(
    tmp_path, poses, rotation, count, units, pose_is
):
    written = [p if pose_is == "effector_in_base" else p.inverse() for p in poses]
    (tmp_path / "p.txt").write_text(matrix_text(written, rotation == "matrix-colmajor", count, units))
    got = read_poses(tmp_path / "p.txt", PoseFormat(units, rotation, pose_is))
    assert got.lines == [1, 2, 3, 4] and got.files is None and got.poses is None
    for a, b in zip(got.effector_in_base, poses):
        dt_m, da_deg = a.distance_to(b)
        assert dt_m < 1e-9 and da_deg < 1e-8


def test_row_major_and_column_major_files_of_the_same_poses_import_the_same_session(tmp_path, poses):
    tables = []
    for rotation in ("matrix", "matrix-colmajor"):
        text = matrix_text(poses, rotation == "matrix-colmajor")
        (tmp_path / rotation).mkdir()
        assert run_import(tmp_path / rotation, text, "--units", "m", "--rotation", rotation) == 0
        tables.append((tmp_path / rotation / "raw" / "s1" / "poses.csv").read_text())
        session = load_session(tmp_path / rotation / "raw" / "s1")
        assert max(p.distance_to(q)[0] for p, q in zip(session.effector_in_base, poses)) < 1e-9
    assert tables[0] == tables[1]
    assert "rotation matrix" in (tmp_path / "matrix" / "raw" / "s1" / REPORT).read_text()


def _bad_matrix_lines():
    """One good row-major line (the identity turned 90° about z, at 0.5 0 0.3) and the bad ones."""
    good = [0, -1, 0, 0.5, 1, 0, 0, 0, 0, 0, 1, 0.3, 0, 0, 0, 1]
    colmajor = np.reshape(good, (4, 4)).T.ravel()
    reflection = [0, 1, 0, 0.5, 1, 0, 0, 0, 0, 0, 1, 0.3, 0, 0, 0, 1]
    scaled = [0, -1.001, 0, 0.5, 1, 0, 0, 0, 0, 0, 1, 0.3, 0, 0, 0, 1]
    last_row = [*good[:12], 0, 0, 0, 2]
    return tuple(" ".join(f"{v:g}" for v in values) for values in (good, colmajor, reflection, scaled, last_row))


GOOD_M, COLMAJOR_M, REFLECTION_M, SCALED_M, LAST_ROW_M = _bad_matrix_lines()
MATRIX_ROW = ["--units", "m", "--rotation", "matrix"]
MATRIX_COL = ["--units", "m", "--rotation", "matrix-colmajor"]
BAD_MATRIX = {
    "column-major read as row-major (16)": (
        [GOOD_M, COLMAJOR_M],
        MATRIX_ROW,
        "row 2",
        "the last row is 0.5 0 0.3 1, not 0 0 0 1; it looks column-major: use --rotation matrix-colmajor",
    ),
    "column-major read as row-major (12)": (
        [" ".join(GOOD_M.split()[:12]), " ".join(c for i, c in enumerate(COLMAJOR_M.split()) if i % 4 != 3)],
        MATRIX_ROW,
        "row 2",
        "not orthonormal",
    ),
    "row-major read as column-major": ([GOOD_M, GOOD_M], MATRIX_COL, "row 1", "looks row-major: use --rotation matrix"),
    "a reflection, after a comment": (
        ["# comments count as lines", GOOD_M, REFLECTION_M],
        MATRIX_ROW,
        "row 3",
        "determinant -1: a reflection",
    ),
    "a block not orthonormal": ([GOOD_M, GOOD_M, SCALED_M], MATRIX_ROW, "row 3", "|R^T R - I| up to 0.002"),
    "a last row that is not 0 0 0 1": ([GOOD_M, LAST_ROW_M], MATRIX_ROW, "row 2", "the last row is 0 0 0 2"),
    "17 numbers": ([GOOD_M, GOOD_M + " 7"], MATRIX_ROW, "row 2", "17 values: --rotation matrix needs 12"),
    "12 and 16 mixed": ([GOOD_M, " ".join(GOOD_M.split()[:12])], MATRIX_ROW, "row 2", "one size per file"),
    "a value that is not a number": ([GOOD_M, GOOD_M.replace("0.3", "0.3q")], MATRIX_ROW, "row 2", "'M34' is '0.3q'"),
    "a header": (["R11 R12 R13 tx"] * 4, MATRIX_ROW, "row 1", "4 values"),
    "--columns": ([GOOD_M], [*MATRIX_ROW, "--columns", "x,y,z"], "poses.txt", "drop --columns"),
}


@pytest.mark.parametrize("case", BAD_MATRIX, ids=list(BAD_MATRIX))
def test_a_matrix_line_that_is_not_a_pose_is_refused_naming_the_line(tmp_path, capsys, case):
    lines, args, where, what = BAD_MATRIX[case]
    assert run_import(tmp_path, "\n".join(lines) + "\n", *args, images=len(lines)) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert where in err and what in err and "Traceback" not in err, err
    assert not (tmp_path / "raw").exists() or not any((tmp_path / "raw").iterdir())


KUKA2 = real_dataset("kuka2_eyeinhand")


@pytest.mark.skipif(KUKA2 is None, reason="../shared/real/kuka2_eyeinhand is absent (real data, not in the repo)")
def test_the_rwhe_calib_kuka_2_pose_file_imports_as_the_benchmark_session_to_1e_9_m(tmp_path):
    """RobotPosesVec.txt (16 row-major numbers a line, metres, effector_in_base) with --rotation matrix
    gives the poses of benchmarks/real.py's own conversion; both sessions then calibrate alike."""
    assert main(["import", str(tmp_path / "raw" / "kuka2"), *kuka2_import_arguments(KUKA2, tmp_path)]) == 0

    imported = load_session(tmp_path / "raw" / "kuka2")
    benchmark = load_session(kuka2_session(KUKA2, tmp_path / "benchmark" / "kuka2"))
    settings = [yaml.safe_load((s.folder / "session.yaml").read_text()) for s in (imported, benchmark)]
    ours, theirs = ({k: doc[k] for k in ("format", "kind", "setup", "target")} for doc in settings)
    assert ours == theirs
    assert imported.frames[["frame", "pose", "file"]].equals(benchmark.frames[["frame", "pose", "file"]])
    assert len(imported.effector_in_base) == 28
    for ours, theirs in zip(imported.effector_in_base, benchmark.effector_in_base):
        distance_m, angle_deg = ours.distance_to(theirs)
        assert distance_m <= 1e-9 and np.radians(angle_deg) <= 1e-9
    assert "ignored in" in (tmp_path / "raw" / "kuka2" / REPORT).read_text()  # SOURCE.md and the pose file itself
    assert recorded_format(tmp_path / "raw" / "kuka2") == PoseFormat("m", "matrix", "effector_in_base")
    assert recorded_format(tmp_path / "benchmark" / "kuka2") is None
