"""Targets whose points are centroids of thresholded discs (the four-dot plate): points.csv's region areas."""

import numpy as np
import pandas as pd
import pytest

from spotcal.calibrate.points import point_data
from spotcal.detect.points import dots_as_points
from spotcal.session.model import Plate

PLATE = Plate()
DOTS = PLATE.dots_in_plate_m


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
