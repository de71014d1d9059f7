"""truth.yaml / truth_dots.csv: consistent with themselves, the session files and the camera model."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
import yaml

from spotcal.core.errors import SessionError
from spotcal.core.transforms import Transform
from spotcal.session.load import load_session
from spotcal.session.model import Plate
from spotcal.session.truth import load_truth


def _close(a, b, atol_m=1e-9, atol_deg=1e-7):
    dt, da = a.distance_to(b)
    return dt < atol_m and da < atol_deg


def _chains_close(truth) -> None:
    half_turn = Transform.from_rotation_translation(np.diag([-1.0, -1.0, 1.0]), np.zeros(3), "plate", "plate")
    for pose_id, pose in truth.poses.items():
        assert _close(truth.camera_in_base @ pose.plate_in_camera, pose.plate_in_base), pose_id
        mounted = truth.plate_in_effector @ half_turn if pose.upside_down else truth.plate_in_effector
        assert _close(pose.effector_in_base @ mounted, pose.plate_in_base), pose_id


def test_lab_truth_chains_close(lab_session):
    truth = load_truth(lab_session)
    assert len(truth.poses) == 17 and not any(p.upside_down for p in truth.poses.values())
    _chains_close(truth)


def test_truth_chains_close_with_every_pose_option(make_session):
    folder = make_session(
        "lab",
        21,
        upside_down_poses=2,
        plate_offset_m=0.01,
        plate_offset_deg=1.0,
        joint_offsets_deg=(0.1, 0.1, 0.1, 0.1, 0.1, 0.1),
        corrupt_pose=0,
        poses=4,
        frames=1,
    )
    _chains_close(load_truth(folder))


def test_truth_dots_are_the_projected_dots(lab_session):
    """Independent of the simulator's helpers: cv2.projectPoints of the true dots and plate centre."""
    session, truth = load_session(lab_session), load_truth(lab_session)
    dots = truth.dots.merge(session.frames[["frame", "pose"]], on="frame")
    for pose_id, rows in dots.groupby("pose"):
        plate_in_camera = truth.poses[pose_id].plate_in_camera
        points = np.vstack([Plate().dots_in_plate_m, np.zeros(3)])
        px, _ = cv2.projectPoints(
            points,
            plate_in_camera.rvec,
            plate_in_camera.translation_m,
            session.camera.matrix,
            session.camera.dist_coeffs,
        )
        expected = px.reshape(-1)
        got = rows[["u1", "v1", "u2", "v2", "u3", "v3", "u4", "v4", "uc", "vc"]].to_numpy()
        np.testing.assert_allclose(got, np.tile(expected, (len(rows), 1)), atol=1e-6)
    assert (truth.dots[[f"visible{k}" for k in range(1, 5)]] == 1).all().all()


def test_reported_poses_differ_from_true_ones_by_the_repeatability(lab_session):
    session, truth = load_session(lab_session), load_truth(lab_session)
    first = session.frames.groupby("pose").head(1)
    moves = np.array(
        [
            session.effector_in_base[i].distance_to(truth.poses[p].effector_in_base)
            for i, p in zip(first.index, first["pose"])
        ]
    )
    # 0.2 mm and 0.02 deg per axis: a 3-D distance of ~0.3 mm and ~0.03 deg, never zero
    assert np.all(moves > 0) and 0.1e-3 < np.median(moves[:, 0]) < 0.6e-3 and 0.01 < np.median(moves[:, 1]) < 0.06
    assert truth.noise["repeatability_m"] == 0.0002


@pytest.mark.parametrize("scenario", ["still", "height", "tilt", "dot_search"])
def test_static_truth_chains_close(make_session, scenario):
    folder = make_session(scenario, 5, frames=2)
    truth = load_truth(folder)
    assert truth.plate_in_effector is None
    for pose in truth.poses.values():
        assert pose.effector_in_base is None
        assert _close(truth.camera_in_base @ pose.plate_in_camera, pose.plate_in_base)


def test_missing_truth_is_named(tmp_path):
    with pytest.raises(SessionError, match="truth.yaml: file not found"):
        load_truth(tmp_path)


def test_bad_matrix_is_named_with_its_pose(make_session, tmp_path):
    folder = make_session("still", 5, frames=2)
    doc = yaml.safe_load((folder / "truth.yaml").read_text())
    doc["poses"][0]["plate_in_camera"][3] = [1, 0, 0, 0]
    (tmp_path / "truth.yaml").write_text(yaml.safe_dump(doc))
    (tmp_path / "truth_dots.csv").write_text((folder / "truth_dots.csv").read_text())
    with pytest.raises(SessionError, match=r"truth.yaml: poses/0/plate_in_camera: .*last row"):
        load_truth(tmp_path)


def test_truth_dots_columns_are_checked(make_session, tmp_path):
    folder = make_session("still", 5, frames=2)
    (tmp_path / "truth.yaml").write_text((folder / "truth.yaml").read_text())
    (tmp_path / "truth_dots.csv").write_text("frame,u1,v1\n0,1,2\n")
    with pytest.raises(SessionError, match="truth_dots.csv: missing column"):
        load_truth(tmp_path)
