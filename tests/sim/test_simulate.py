"""The simulator's images against its own truth, and its determinism."""

from __future__ import annotations

import filecmp

import cv2
import numpy as np
import pandas as pd
import pytest
import yaml

from fixtures.colours import colour_regions
from spotcal.core.camera import Camera
from spotcal.core.plate import DOT_RADIUS_M, PLATE, bgr
from spotcal.session.load import load_session
from spotcal.session.model import Detection
from spotcal.session.truth import load_truth
from spotcal.sim import simulate_session


def weighted_centroid(image: np.ndarray, u: float, v: float, radius_px: float) -> tuple[float, float]:
    """Centroid of the difference from the plate colour inside a disc around (u, v)."""
    r = int(np.ceil(radius_px))
    u0, v0 = int(round(u)) - r, int(round(v)) - r
    window = image[v0 : v0 + 2 * r + 1, u0 : u0 + 2 * r + 1].astype(float)
    yy, xx = np.mgrid[0 : 2 * r + 1, 0 : 2 * r + 1]
    weight = np.linalg.norm(window - bgr(PLATE), axis=2)
    weight[(xx + u0 - u) ** 2 + (yy + v0 - v) ** 2 > radius_px**2] = 0
    return (weight * xx).sum() / weight.sum() + u0, (weight * yy).sum() / weight.sum() + v0


def dots_with_pose(folder) -> pd.DataFrame:
    poses = pd.read_csv(folder / "poses.csv")[["frame", "pose"]]
    return load_truth(folder).dots.merge(poses, on="frame")


def centroid_errors(folder) -> list[float]:
    truth = load_truth(folder)
    errors = []
    for row in dots_with_pose(folder).itertuples():
        image = cv2.imread(str(folder / f"frames/{row.frame:04d}.png"))
        depth_m = truth.poses[row.pose].plate_in_camera.translation_m[2]
        for k in range(1, 5):
            u, v = getattr(row, f"u{k}"), getattr(row, f"v{k}")
            cu, cv = weighted_centroid(image, u, v, 1.35 * DOT_RADIUS_M * Camera().fx / depth_m)
            errors.append(np.hypot(cu - u, cv - v))
    return errors


# At 40 cm a dot is ~40 px across and the lens distortion alone moves the centroid of its image
# up to 0.05 px from the image of its centre (measured by 32x32 sub-sampling), hence the looser bound.
@pytest.mark.parametrize(
    "scenario, options, tolerance_px",
    [("lab", {"poses": 5, "frames": 1}, 0.05), ("still", {"distance_m": 0.4, "frames": 1}, 0.08)],
)
def test_noise_free_dot_centroids_match_the_projected_centres(make_session, scenario, options, tolerance_px):
    folder = make_session(scenario, 3, noise_sigma=0.0, lighting=False, **options)
    errors = centroid_errors(folder)
    assert max(errors) < tolerance_px, f"centroid vs projected dot centre: max {max(errors):.4f} px"


def test_same_seed_gives_identical_files_and_another_seed_does_not(tmp_path):
    options = {"poses": 2, "frames": 2}
    a = simulate_session(tmp_path / "a", "lab", 11, **options)
    b = simulate_session(tmp_path / "b", "lab", 11, threads=3, **options)  # frames written on threads
    c = simulate_session(tmp_path / "c", "lab", 12, **options)
    names = ["session.yaml", "poses.csv", "truth.yaml", "truth_dots.csv"] + [f"frames/{i:04d}.png" for i in range(4)]
    match, mismatch, errors = filecmp.cmpfiles(a, b, names, shallow=False)
    assert mismatch == [] and errors == [] and len(match) == len(names)
    _, differ, _ = filecmp.cmpfiles(a, c, names, shallow=False)
    assert {"poses.csv", "truth.yaml", "frames/0000.png"} <= set(differ)


def test_lab_session_shape_and_reachability(lab_session):
    session = load_session(lab_session)
    truth = load_truth(lab_session)
    assert session.kind == "calibration" and len(session.frames) == 170 and session.poses == list(range(17))
    from spotcal.core.robot import load_robot, urdf_path

    robot = load_robot(str(urdf_path(session.robot.urdf)))
    joints = session.frames[[f"q{j}" for j in range(1, 7)]].to_numpy()
    assert all(robot.within_limits(q) for q in joints)
    camera = session.camera
    for pose_id, pose in truth.poses.items():
        distance = np.linalg.norm(pose.plate_in_camera.translation_m)
        assert 0.95 < distance < 1.25, f"pose {pose_id}: plate {distance:.3f} m from the camera"
        towards_camera = -pose.plate_in_camera.translation_m / distance
        assert pose.plate_in_camera.rotation[:, 2] @ towards_camera > np.cos(np.radians(25))
    uv = truth.dots[[f"{a}{k}" for k in (1, 2, 3, 4) for a in "uv"]].to_numpy().reshape(-1, 2)
    assert uv[:, 0].min() > 10 and uv[:, 0].max() < camera.width - 10
    assert uv[:, 1].min() > 10 and uv[:, 1].max() < camera.height - 10


def test_poses_spread_over_the_view(lab_session):
    centres = dots_with_pose(lab_session).groupby("pose")[["uc", "vc"]].first().to_numpy()
    assert np.ptp(centres[:, 0]) > 300 and np.ptp(centres[:, 1]) > 200


@pytest.mark.parametrize("frame", [0, 85, 169])
def test_dots_pass_the_thesis_colour_boxes_and_the_robot_is_too_big(lab_session, frame):
    """Table 3 boxes: three green dot regions and one red one within [35, 2000] px; the arm is red too."""
    detection = Detection()
    image = cv2.imread(str(lab_session / f"frames/{frame:04d}.png"))
    green, red = colour_regions(image, detection.green), colour_regions(image, detection.red)
    in_range = lambda sizes: sizes[(sizes >= detection.min_size) & (sizes <= detection.max_size)]  # noqa: E731
    assert len(in_range(green)) == 3 and len(in_range(red)) == 1
    assert red.max() > detection.max_size  # robot paint


def test_static_dots_stay_within_the_size_filter_from_40_to_120_cm(make_session):
    detection = Detection()
    for distance in (0.4, 1.2):
        folder = make_session("still", 4, distance_m=distance, frames=1)
        sizes = colour_regions(cv2.imread(str(folder / "frames/0000.png")), detection.green)
        sizes = sizes[sizes >= 10]
        assert len(sizes) == 3 and sizes.min() >= detection.min_size and sizes.max() <= detection.max_size


def _known_and_truth(folder):
    session, truth = load_session(folder), load_truth(folder)
    first = session.frames.groupby("pose").first()
    return session, first, truth


def test_height_column_is_the_true_rise_of_the_plate(make_session):
    session, first, truth = _known_and_truth(make_session("height", 17, frames=1))
    assert session.kind == "static" and list(first.index) == list(range(8))
    z = np.array([truth.poses[p].plate_in_base.translation_m[2] for p in first.index])
    np.testing.assert_allclose(z - z[0], first["height"], atol=1e-9)
    np.testing.assert_allclose(np.diff(first["height"]), 0.02, atol=1e-9)


def test_tilt_column_is_the_nominal_tilt_and_the_studs_add_half_a_centimetre(make_session):
    """Thesis §3.3 (Fig. 18): the studs (~0.5 cm) make the true tilt larger than the brick count says."""
    _, first, truth = _known_and_truth(make_session("tilt", 18, frames=1))
    normal_z = np.array([truth.poses[p].plate_in_base.rotation[2, 2] for p in first.index])
    true_rise = 0.30 * np.sin(np.arccos(np.clip(normal_z, -1, 1)))
    nominal_rise = 0.30 * np.sin(first["tilt"].to_numpy())
    np.testing.assert_allclose(nominal_rise, 0.02 * np.arange(len(first)), atol=1e-9)
    assert true_rise[0] == pytest.approx(0, abs=1e-9)
    np.testing.assert_allclose(true_rise[1:] - nominal_rise[1:], 0.0045, atol=0.0011)
    distance = np.linalg.norm(truth.poses[0].plate_in_camera.translation_m)
    assert 0.75 < distance < 0.85


def test_dot_search_points_are_measured_to_half_a_centimetre(make_session):
    folder = make_session("dot_search", 22, frames=1)
    _, first, truth = _known_and_truth(folder)
    true = np.array([truth.poses[p].plate_in_base.translation_m for p in first.index])
    error = first[["gx", "gy", "gz"]].to_numpy() - true
    assert np.all(np.abs(error) <= 0.005) and np.any(np.abs(error) > 0)
    np.testing.assert_allclose(true[:2], [[0.999, 0.243, 0.020], [0.976, -0.259, 0.092]])  # thesis Table 2
    doc = yaml.safe_load((folder / "session.yaml").read_text())
    assert doc["calibration"] == "lab"
    np.testing.assert_allclose(
        truth.camera_in_base.matrix, load_truth(make_session("still", 5, frames=2)).camera_in_base.matrix
    )


@pytest.mark.parametrize("distance_m", [0.4, 0.8, 1.1])
def test_still_plate_sits_at_the_asked_distance(make_session, distance_m):
    _, first, truth = _known_and_truth(make_session("still", 1, distance_m=distance_m, frames=1))
    assert truth.poses[0].plate_in_camera.translation_m[2] == pytest.approx(distance_m, abs=1e-9)
