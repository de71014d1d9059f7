"""Each simulator option does what it says, seen in the written files."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pytest
import yaml

from fixtures.colours import colour_regions
from spotcal.cli import main
from spotcal.session.load import load_session
from spotcal.session.model import Detection, Plate
from spotcal.session.truth import load_truth
from spotcal.sim import Options, simulate_session

SMALL = {"poses": 3, "frames": 2}


def _in_range(sizes):
    detection = Detection()
    return sizes[(sizes >= detection.min_size) & (sizes <= detection.max_size)]


def _frame(folder, frame: int) -> np.ndarray:
    return cv2.imread(str(folder / f"frames/{frame:04d}.png"))


def _reported_vs_true(folder) -> np.ndarray:
    session, truth = load_session(folder), load_truth(folder)
    first = session.frames.groupby("pose").head(1)
    return np.array(
        [
            session.effector_in_base[i].distance_to(truth.poses[p].effector_in_base)
            for i, p in zip(first.index, first["pose"])
        ]
    )


def test_corrupt_pose_is_off_by_5_cm_and_5_degrees(make_session):
    moves = _reported_vs_true(make_session("lab", 8, corrupt_pose=1, **SMALL))
    np.testing.assert_allclose(moves[1], [0.05, 5.0], rtol=1e-6)
    assert np.all(moves[[0, 2], 0] < 0.002)


def test_joint_offsets_are_added_to_the_reported_joints(make_session):
    offsets = (0.1, -0.05, 0.2, 0.0, 0.3, -0.1)
    folder = make_session("lab", 8, joint_offsets_deg=offsets, repeatability_m=0.0, repeatability_deg=0.0, **SMALL)
    session = load_session(folder)
    q_true = yaml.safe_load((folder / "truth.yaml").read_text())["poses"]
    reported = session.frames.groupby("pose").first()[[f"q{j}" for j in range(1, 7)]]
    for pose, q in reported.iterrows():
        np.testing.assert_allclose(np.degrees(q.to_numpy() - q_true[pose]["q_true"]), offsets, atol=1e-6)


def test_a_position_error_is_affine_about_the_poses_mean_and_recorded(make_session):
    """The reported positions t give the true ones as t + B (t - mean t), the `affine` arm model's form."""
    b = np.array([[0.005, -0.002, 0.0], [0.001, 0.004, 0.0], [0.0, 0.003, -0.005]])
    clean = {"poses": 4, "frames": 1, "repeatability_m": 0.0, "repeatability_deg": 0.0}
    folder = make_session("charuco", 3, position_error=b.ravel().tolist(), **clean)
    session, truth = load_session(folder), yaml.safe_load((folder / "truth.yaml").read_text())
    reported = np.stack([e.translation_m for e in session.effector_in_base])
    true = np.stack([np.asarray(truth["poses"][p]["effector_in_base"])[:3, 3] for p in session.frames["pose"]])
    np.testing.assert_allclose(reported + (reported - reported.mean(axis=0)) @ b.T, true, atol=1e-9)
    assert not np.allclose(reported, true, atol=1e-4)
    assert truth["noise"]["position_error"] == b.ravel().tolist()
    with pytest.raises(ValueError, match="board scenarios"):
        simulate_session(folder.parent / "lab", "lab", 1, position_error=b.ravel().tolist(), **SMALL)


def test_plate_offset_makes_session_yaml_state_the_nominal_mounting(make_session):
    folder = make_session("lab", 8, plate_offset_m=0.01, plate_offset_deg=2.0, **SMALL)
    session, truth = load_session(folder), load_truth(folder)
    assert session.plate.in_effector_known is False
    np.testing.assert_allclose(session.plate.in_effector.matrix, Plate().in_effector.matrix, atol=1e-12)
    np.testing.assert_allclose(truth.plate_in_effector.distance_to(session.plate.in_effector), [0.01, 2.0], rtol=1e-6)


def test_upside_down_poses_put_the_red_dot_where_dot_3_belongs(make_session):
    normal = load_truth(make_session("lab", 9, **SMALL))
    turned = load_truth(make_session("lab", 9, upside_down_poses=1, **SMALL))
    flags = {p: t.upside_down for p, t in turned.poses.items()}
    assert sum(flags.values()) == 1
    for a, b in zip(normal.dots.itertuples(), turned.dots.itertuples()):
        pose = a.frame // SMALL["frames"]
        expected = [a.u3, a.v3, a.u4, a.v4, a.u1, a.v1] if flags[pose] else [a.u1, a.v1, a.u2, a.v2, a.u3, a.v3]
        np.testing.assert_allclose([b.u1, b.v1, b.u2, b.v2, b.u3, b.v3], expected, atol=1e-9)
    for pose in turned.poses.values():
        assert pose.plate_in_camera.rotation[2, 2] < 0  # the dotted face still looks at the camera


def test_missing_dot_leaves_two_green_dots(make_session):
    folder = make_session("lab", 10, missing_dot=3, **SMALL)
    truth = load_truth(folder)
    assert (truth.dots["visible3"] == 0).all() and (truth.dots["visible2"] == 1).all()
    assert len(_in_range(colour_regions(_frame(folder, 0), Detection().green))) == 2


def test_occluded_frames_hide_one_dot(make_session):
    folder = make_session("lab", 10, occluded_frames=0.5, poses=3, frames=4)
    dots = load_truth(folder).dots
    hidden = dots[[f"visible{k}" for k in range(1, 5)]].sum(axis=1) == 3
    assert 0 < hidden.sum() < len(dots)
    frame = int(dots.loc[hidden, "frame"].iloc[0])
    image = _frame(folder, frame)
    found = len(_in_range(colour_regions(image, Detection().green))) + len(
        _in_range(colour_regions(image, Detection().red))
    )
    assert found == 3


def test_stray_objects_add_dot_sized_colour_regions(make_session):
    plain = _frame(make_session("lab", 11, **SMALL), 0)
    stray = _frame(make_session("lab", 11, stray_objects=8, **SMALL), 0)
    detection = Detection()
    count = lambda image: sum(len(_in_range(colour_regions(image, box))) for box in (detection.green, detection.red))  # noqa: E731
    assert count(plain) == 4 and count(stray) > 4


def test_glare_brightens_the_plate_only(make_session):
    plain = _frame(make_session("lab", 12, noise_sigma=0.0, **SMALL), 0).astype(int)
    glare = _frame(make_session("lab", 12, noise_sigma=0.0, glare=True, **SMALL), 0).astype(int)
    diff = (glare - plain).max(axis=2)
    assert diff.max() > 80 and diff.min() >= 0
    assert np.count_nonzero(diff > 5) < 3000  # a highlight, not a lighting change


def test_motion_blur_softens_the_first_frame_of_a_pose(make_session):
    folder = make_session("lab", 13, noise_sigma=0.0, motion_blur_px=8.0, **SMALL)
    sharpness = [cv2.Laplacian(cv2.cvtColor(_frame(folder, i), cv2.COLOR_BGR2GRAY), cv2.CV_64F).var() for i in (0, 1)]
    assert sharpness[0] < 0.7 * sharpness[1]


def test_noise_changes_every_frame_and_noise_free_frames_repeat(make_session):
    noisy = make_session("lab", 14, **SMALL)
    clean = make_session("lab", 14, noise_sigma=0.0, **SMALL)
    assert not np.array_equal(_frame(noisy, 0), _frame(noisy, 1))
    assert np.array_equal(_frame(clean, 0), _frame(clean, 1))
    spread = np.std(_frame(noisy, 0).astype(float) - _frame(clean, 0))
    assert 1.0 < spread < 2.5  # 1.5 grey levels plus flicker


def test_nearer_plates_look_brighter(make_session):
    def green_value(distance_m):
        image = _frame(make_session("still", 15, distance_m=distance_m, frames=1), 0)
        hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV)
        green = (hsv[..., 0] > 35) & (hsv[..., 0] < 56) & (hsv[..., 1] > 100)
        return np.median(hsv[..., 2][green])

    assert green_value(0.4) > green_value(1.2) + 20


def test_bad_options_are_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match="unknown simulator option.*glair"):
        simulate_session(tmp_path, "lab", 1, glair=True)
    with pytest.raises(ValueError, match="missing_dot must be 0..4"):
        simulate_session(tmp_path, "lab", 1, missing_dot=5)
    with pytest.raises(ValueError, match="unknown scenario 'moon'"):
        simulate_session(tmp_path, "moon", 1)
    with pytest.raises(ValueError, match="pose_spread must be one of lab, wide, got 'huge'"):
        simulate_session(tmp_path, "charuco", 1, pose_spread="huge")
    with pytest.raises(ValueError, match="pose_spread wide is an eye_to_hand option"):
        simulate_session(tmp_path, "charuco", 1, pose_spread="wide", setup="eye_in_hand")


def test_cli_documents_every_option(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    text = capsys.readouterr().out
    for f in dataclasses.fields(Options):
        assert "--" + f.name.replace("_", "-") in text


def test_cli_writes_a_loadable_session(tmp_path, capsys):
    out = tmp_path / "still_cli"
    code = main(
        [
            "simulate",
            str(out),
            "--scenario",
            "still",
            "--seed",
            "3",
            "--frames",
            "2",
            "--distance-m",
            "0.8",
            "--glare",
            "--no-lighting",
        ]
    )
    assert code == 0 and capsys.readouterr().out.strip() == str(out)
    session = load_session(out)
    assert session.kind == "static" and len(session.frames) == 2
    options = yaml.safe_load((out / "session.yaml").read_text())["simulation"]["options"]
    assert options["glare"] is True and options["lighting"] is False and options["distance_m"] == 0.8


def test_cli_reports_impossible_placements_without_a_traceback(tmp_path, capsys):
    code = main(["simulate", str(tmp_path / "x"), "--scenario", "still", "--distance-m", "0.1"])
    assert code == 2 and "does not fit in the image" in capsys.readouterr().err


def test_chroma_noise_changes_colour_not_only_brightness(make_session):
    def colour_noise(folder, reference):
        diff = _frame(folder, 0).astype(float) - _frame(reference, 0)
        return np.std(diff[..., 0] - diff[..., 2])

    clean = make_session("lab", 14, noise_sigma=0.0, **SMALL)
    luma = make_session("lab", 14, **SMALL)
    chroma = make_session("lab", 14, chroma_noise_sigma=4.0, **SMALL)
    assert colour_noise(luma, clean) < 1.0  # the same noise in B, G and R: rounding only
    assert colour_noise(chroma, luma) > 3.0
