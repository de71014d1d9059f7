"""Thesis §3.2: dot positions in the camera frame from the four dot pixels."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fixtures.plates import CAMERA, SIDE, frames_table, random_poses, truth
from spotcal.core.camera import Camera, pinhole_rays, undistort_px
from spotcal.core.errors import SessionError
from spotcal.localise import thesis as L
from spotcal.localise.pnp import dots_from_pose, project_dots
from spotcal.localise.tables import pixels, pose_table, positions_table, read_ok_frames
from spotcal.session.model import Capture, Plate


def test_true_pixels_give_true_positions_within_0_1_mm():
    poses = random_poses(60, seed=3)
    result = L.localise(project_dots(poses, CAMERA, SIDE), CAMERA, SIDE)
    assert np.linalg.norm(result.dots_m - truth(poses), axis=-1).max() < 1e-4
    assert result.converged.all()


def test_ignoring_distortion_as_the_thesis_costs_millimetres():
    poses = random_poses(30, seed=4)
    result = L.localise(project_dots(poses, CAMERA, SIDE), CAMERA, SIDE, undistort=False)
    assert np.linalg.norm(result.dots_m - truth(poses), axis=-1).max() > 2e-3


def test_z4_closed_form_puts_dot_4_in_the_plane_of_1_2_3():
    """Eq. 22 on arbitrary depths: the four points are coplanar."""
    rng = np.random.default_rng(0)
    ray = pinhole_rays(CAMERA, rng.uniform(100, 600, (20, 4, 2)))
    z = L.depths(rng.uniform(0.5, 1.5, (20, 3)), ray)
    p = z[:, :, None] * ray
    volume = np.einsum("ij,ij->i", p[:, 3] - p[:, 0], np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]))
    assert np.abs(volume).max() < 1e-12


def test_z4_matches_eq_22_as_printed():
    """Eq. 22 with the thesis's α, β, γ written out term by term (x'/f, y'/f are the ray's x, y)."""
    rng = np.random.default_rng(1)
    ray = pinhole_rays(CAMERA, rng.uniform(100, 600, (10, 4, 2)))
    z = rng.uniform(0.5, 1.5, (10, 3))
    X, Y = ray[..., 0], ray[..., 1]
    z1, z2, z3 = z.T
    alpha = (z2 * X[:, 1] - z1 * X[:, 0]) * (z3 * Y[:, 2] - z1 * Y[:, 0]) - (z2 * Y[:, 1] - z1 * Y[:, 0]) * (
        z3 * X[:, 2] - z1 * X[:, 0]
    )
    beta = (z2 * Y[:, 1] - z1 * Y[:, 0]) * (z3 - z1) - (z2 - z1) * (z3 * Y[:, 2] - z1 * Y[:, 0])
    gamma = (z2 - z1) * (z3 * X[:, 2] - z1 * X[:, 0]) - (z2 * X[:, 1] - z1 * X[:, 0]) * (z3 - z1)
    z4 = (z1 * alpha + z1 * X[:, 0] * beta + z1 * Y[:, 0] * gamma) / (alpha + X[:, 3] * beta + Y[:, 3] * gamma)
    np.testing.assert_allclose(L.z4_from_planarity(z, ray), z4, rtol=1e-12)


def test_residuals_are_squared_side_mismatch_in_cm2():
    """Eq. 23 / f²: a square of side 7.1 cm against a = 7 cm gives 7.1² − 7² = 1.41 cm²."""
    poses = random_poses(5, seed=5)
    ideal = undistort_px(CAMERA, project_dots(poses, CAMERA, 0.071))
    ray = pinhole_rays(CAMERA, ideal)
    z = dots_from_pose(poses, Plate(side_m=0.071).dots_in_plate_m)[:, :, 2]
    np.testing.assert_allclose(L.residuals(z, ray, SIDE), 7.1**2 - 7**2, rtol=1e-6)
    np.testing.assert_allclose(L.cost(z[:, :3], ray, SIDE), 4 * 1.41**2, rtol=1e-5)


def test_start_point_is_exact_for_a_plate_facing_the_camera_on_the_axis():
    """Eq. 27-32 assume the plate perpendicular to the optical axis: then d_j = f a / z."""
    camera = Camera(fx=1100.0, fy=1100.0, dist=(0, 0, 0, 0, 0))
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_euler("x", 180, degrees=True).as_matrix()
    pose[2, 3] = 0.9
    ideal = project_dots(pose[None], camera, SIDE)
    np.testing.assert_allclose(L.start_depths(ideal, camera, SIDE), 0.9, rtol=1e-9)


def test_thesis_start_can_end_in_the_mirror_minimum_and_ippe_starts_avoid_it():
    """g has a second local minimum for tilted plates (the thesis says one); documented in docs."""
    poses = random_poses(300, seed=7, max_tilt_deg=35)
    px = project_dots(poses, CAMERA, SIDE)
    thesis = L.localise(px, CAMERA, SIDE)
    both = L.localise(px, CAMERA, SIDE, starts="thesis+ippe")
    wrong = np.linalg.norm(thesis.dots_m - truth(poses), axis=-1).max(axis=1) > 1e-3
    assert wrong.any() and (thesis.g[wrong] > 0.1).all()
    assert np.linalg.norm(both.dots_m - truth(poses), axis=-1).max() < 1e-4


def test_weights_follow_eq_33_34():
    g = np.array([1.0, 2.0, 4.0])
    np.testing.assert_allclose(L.weights(g), np.array([1, 0.5, 0.25]) / 1.75)
    np.testing.assert_allclose(L.weighted_mean([[0.0], [3.5], [7.0]], g), [(0 + 1.75 + 1.75) / 1.75])
    np.testing.assert_allclose(L.weights([0.0, 0.0, 1.0]), [0.5, 0.5, 0.0])


def test_pose_table_averages_good_frames_and_reports_max_g(tmp_path):
    poses = np.repeat(random_poses(2, seed=8), 3, axis=0)
    frames = frames_table(poses, [0, 0, 0, 1, 1, 1])
    frames.loc[5, "status"] = "missing_red"
    path = tmp_path / "frames.csv"
    frames.to_csv(path, index=False)
    ok = read_ok_frames(path)
    positions = positions_table(ok, L.localise(pixels(ok), CAMERA, SIDE))
    positions.loc[4, "error"] = 10.0  # above max_error: left out of pose 1
    table = pose_table(positions, max_error=3.9)
    assert table["frames"].tolist() == [3, 1]
    centre = truth(poses[[0, 3]]).mean(axis=1)
    np.testing.assert_allclose(table[["X", "Y", "Z"]].to_numpy(), centre, atol=1e-4)


def test_ok_frame_without_pixels_names_file_and_row(tmp_path):
    frames = frames_table(random_poses(3, seed=9), [0, 0, 0])
    frames.loc[1, "u3"] = np.nan
    frames.loc[2, "status"] = "missing_green"
    path = tmp_path / "frames.csv"
    frames.to_csv(path, index=False)
    with pytest.raises(SessionError, match=r"frames.csv, row 2: .*'u3'"):
        read_ok_frames(path)


def test_max_error_of_table_3_passes_good_frames_and_catches_most_wrong_dots():
    """Table 3, max_error = 3.9 (cm², docs/localisation.md): frames with half-pixel noise pass;
    §3.1 relies on the minimisation error to catch a wrongly picked region, which it does for
    most picks 50 px off, not for all (a shifted dot can still fit a tilted rhombus)."""
    max_error = Capture().max_error
    rng = np.random.default_rng(13)
    px = project_dots(random_poses(100, seed=14), CAMERA, SIDE) + rng.normal(0, 0.5, (100, 4, 2))
    assert np.mean(L.localise(px, CAMERA, SIDE).error <= max_error) >= 0.95
    wrong = px.copy()
    angle = rng.uniform(0, 2 * np.pi, 100)
    wrong[:, 2] += 50 * np.column_stack([np.cos(angle), np.sin(angle)])
    caught = np.mean(L.localise(wrong, CAMERA, SIDE).error > max_error)
    assert 0.6 < caught < 1.0


def test_ok_frame_with_coinciding_dots_names_file_and_row(tmp_path):
    frames = frames_table(random_poses(3, seed=10), [0, 0, 0])
    frames.loc[2, ["u2", "v2"]] = frames.loc[2, ["u1", "v1"]].to_numpy()
    path = tmp_path / "frames.csv"
    frames.to_csv(path, index=False)
    with pytest.raises(SessionError, match=r"frames.csv, row 3: .*less than 1.0 px apart"):
        read_ok_frames(path)
