"""Targets whose points are centroids of thresholded discs (the four-dot plate) in the point engine:
points.csv's region areas, the centroid-to-centre move for either setup, and the engine's answer."""

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from spotcal.calibrate import refine
from spotcal.calibrate.ideal import synthetic_pose_data
from spotcal.calibrate.point_pipeline import calibrate_points
from spotcal.calibrate.points import point_data
from spotcal.calibrate.synthetic import random_rig, synthetic_point_data
from spotcal.calibrate.weighting import NoiseModel
from spotcal.core.camera import Camera
from spotcal.detect.points import dots_as_points
from spotcal.session.model import Plate

PLATE = Plate()
DOTS = PLATE.dots_in_plate_m
RADIUS_M = 0.0075
QUIET = NoiseModel(0.01, 0.0, 1e-6, 1e-7)  # detection and arm far below the centroid's bias at 0.4 m


def frames_table() -> pd.DataFrame:
    """frames.csv rows of two poses, one frame of which is not ok."""
    rng = np.random.default_rng(0)
    table = pd.DataFrame({"frame": [0, 1, 2, 3], "pose": [0, 0, 1, 1], "status": ["ok", "ok", "missing_red", "ok"]})
    for k in range(1, 5):
        table[f"u{k}"], table[f"v{k}"] = rng.uniform(0, 700, 4), rng.uniform(0, 500, 4)
        table[f"size{k}"] = [180 + k, 190 + k, 0, 200 + k]
    return table


def test_dots_as_points_writes_the_region_areas_and_point_data_reads_their_pose_means():
    frames = frames_table()
    points = dots_as_points(frames)
    assert list(points.columns) == ["frame", "pose", "point", "u", "v", "area_px"]
    assert len(points) == 12 and 2 not in points["frame"].to_numpy()
    np.testing.assert_array_equal(points.set_index(["frame", "point"]).loc[(3, 1), "area_px"], 202)
    effector = {0: np.eye(4), 1: np.eye(4)}
    data = point_data(points, effector, DOTS, "eye_to_hand", target_frame="plate")
    np.testing.assert_allclose(data.areas_px, [[186, 187, 188, 189], [201, 202, 203, 204]])
    np.testing.assert_array_equal(data.subset([1]).areas_px, data.areas_px[[1]])
    assert point_data(points.drop(columns="area_px"), effector, DOTS, "eye_to_hand").areas_px is None


def test_an_area_that_is_not_a_number_names_its_row():
    from spotcal.core.errors import SessionError

    points = dots_as_points(frames_table()).astype({"area_px": object})
    points.loc[5, "area_px"] = "big"
    with pytest.raises(SessionError, match="area_px"):
        point_data(points, {0: np.eye(4), 1: np.eye(4)}, DOTS, "eye_to_hand")


def test_the_general_centring_is_the_four_dot_one_on_eye_to_hand_data():
    rng = np.random.default_rng(4)
    rig = random_rig("eye_to_hand", rng, poses=9, camera=Camera(), target_points_m=DOTS, distance_m=1.0)
    frames = np.full(9, 10)
    data = synthetic_pose_data(rig.sensor, rig.effector_in_base, rig.mount, rig.camera, DOTS, frames, QUIET, rng)
    sizes = rng.uniform(150, 250, (9, 4))
    old, old_radius = refine.centred_on_dots(data, rig.camera, DOTS, rig.sensor, rig.mount, sizes)
    points = replace(data.points(DOTS), areas_px=sizes)
    new, new_radius = refine.centred_on_discs(points, rig.camera, rig.sensor, rig.mount)
    assert new_radius == pytest.approx(old_radius, rel=1e-12)
    np.testing.assert_allclose(new.pixels_px, old.dots_px, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(new.areas_px, sizes)


def disc_rig(setup: str, seed: int, missing: float = 0.0):
    """A rig of the four dots 0.4 m from the camera, tilted up to 35°, observed as a centroid detector
    would: the disc images' centroids (radius 7.5 mm) and areas; and the true centres' pixels."""
    rng = np.random.default_rng(seed)
    rig = random_rig(setup, rng, poses=8, target_points_m=DOTS, distance_m=0.4)
    centres = synthetic_point_data(rig, QUIET, rng, frames=10, missing=missing)
    target_in_camera = np.linalg.inv(rig.sensor.matrix) @ rig.chain() @ rig.mount.matrix
    offsets, areas = refine.dot_images(target_in_camera, rig.camera, DOTS, RADIUS_M)
    seen = np.isfinite(centres.pixels_px[..., 0])
    detected = replace(centres, pixels_px=centres.pixels_px + offsets, areas_px=np.where(seen, areas, np.nan))
    return rig, centres, detected, offsets


@pytest.mark.parametrize("setup", ["eye_to_hand", "eye_in_hand"])
def test_the_centring_moves_disc_centroids_to_the_centres_images_in_either_setup(setup):
    rig, centres, detected, offsets = disc_rig(setup, 7, missing=0.1)
    moved, radius_m = refine.centred_on_discs(detected, rig.camera, rig.sensor, rig.mount)
    assert radius_m == pytest.approx(RADIUS_M, rel=1e-4)
    assert np.nanmax(np.abs(offsets)) > 0.1  # far beyond this detection noise
    np.testing.assert_allclose(moved.pixels_px, centres.pixels_px, atol=1e-4)  # NaN where unseen, on both


@pytest.mark.parametrize("setup", ["eye_to_hand", "eye_in_hand"])
def test_the_engine_with_areas_recovers_the_rig_better_than_without_the_move(setup):
    rig, _, detected, _ = disc_rig(setup, 3)
    errors = {}
    for name, data in {"moved": detected, "not moved": replace(detected, areas_px=None)}.items():
        found = calibrate_points("discs", data, rig.camera, rig.mount, mount_known=True, bootstrap_samples=0)
        dt, da = found.recommended.sensor.distance_to(rig.sensor)
        errors[name] = (dt * 1e3, da)
        assert (found.disc_radius_m is not None) == (name == "moved")
    assert found.disc_radius_m is None
    assert errors["moved"][0] < 0.5 * errors["not moved"][0] and errors["moved"][1] < 0.5 * errors["not moved"][1]
