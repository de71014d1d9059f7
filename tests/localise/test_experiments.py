"""The still-plate experiments of thesis §3.2.3 (Fig. 13-18) on tables with known answers."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from spotcal.localise import experiments as E
from spotcal.localise.pnp import dots_from_pose
from spotcal.localise.tables import DOT_COLUMNS
from spotcal.session.model import Plate

SIDE = 0.07
DOTS_IN_PLATE = Plate(side_m=SIDE).dots_in_plate_m


def table(dots, pose, g=None):
    """A positions / pose_positions-like table from dot positions (n, 4, 3)."""
    out = pd.DataFrame(dots.reshape(-1, 12), columns=DOT_COLUMNS)
    out.insert(0, "pose", pose)
    out.insert(0, "frame", np.arange(len(out)))
    out[["X", "Y", "Z"]] = dots.mean(axis=1)
    out["g"] = np.ones(len(out)) if g is None else g
    return out


def flat_pose(z_m, tilt_rad=0.0, axis=(1.0, 0.0, 0.0)):
    """A plate facing a camera that looks along its normal, tilted about an in-plate axis."""
    m = np.eye(4)
    tilt = Rotation.from_rotvec(tilt_rad * np.asarray(axis) / np.linalg.norm(axis))
    m[:3, :3] = (Rotation.from_euler("x", 180, degrees=True) * tilt).as_matrix()
    m[2, 3] = z_m
    return m


def test_scatter_is_about_the_mean_of_each_dot():
    rng = np.random.default_rng(0)
    dots = dots_from_pose(np.array([flat_pose(0.8)] * 30), DOTS_IN_PLATE) + rng.normal(0, 0.005, (30, 4, 3))
    out = E.scatter(table(dots, 0))
    assert len(out) == 120 and set(out["dot"]) == {1, 2, 3, 4}
    np.testing.assert_allclose(out.groupby("dot")[["dx_m", "dy_m", "dz_m"]].sum(), 0, atol=1e-12)


def test_still_frames_take_the_first_30_of_the_largest_pose():
    dots = dots_from_pose(np.array([flat_pose(0.8)] * 40), DOTS_IN_PLATE)
    positions = table(dots, [0] * 5 + [1] * 35)
    frames = E.still_frames(positions)
    assert len(frames) == 30 and set(frames["pose"]) == {1} and frames["frame"].iloc[0] == 5


def test_running_weighted_mean_ends_at_zero_and_starts_at_the_first_frame():
    """Fig. 14-16: i = 1 is the first frame alone, i = n the eq. 34 mean of all."""
    dots = dots_from_pose(np.array([flat_pose(0.8)] * 4), DOTS_IN_PLATE)
    dots[:, :, 2] += np.array([0.01, -0.02, 0.0, 0.03])[:, None]
    g = np.array([1.0, 2.0, 1.0, 4.0])
    out = E.running_weighted_z(table(dots, 0, g))
    q = 1 / g
    running = [0.01, (0.01 * q[0] - 0.02 * q[1]) / q[:2].sum(), (0.01 * q[0] - 0.02 * q[1]) / q[:3].sum()]
    final = (0.01 * q[0] - 0.02 * q[1] + 0.03 * q[3]) / q.sum()
    np.testing.assert_allclose(out["dz_centre_m"], [r - final for r in running] + [0], atol=1e-12)
    assert out["frames"].tolist() == [1, 2, 3, 4]


def test_height_response_recovers_the_rise():
    heights = pd.Series([0.0, 0.02, 0.04], index=[0, 1, 2])
    dots = dots_from_pose(np.array([flat_pose(0.9 - h) for h in heights]), DOTS_IN_PLATE)
    out = E.height_response(table(dots, [0, 1, 2]), heights)
    np.testing.assert_allclose(
        out[["dz1_m", "dz2_m", "dz3_m", "dz4_m", "dZ_m"]], np.repeat(heights.to_numpy()[:, None], 5, 1), atol=1e-12
    )


@pytest.mark.parametrize("axis", [(1, 0, 0), (1, 1, 0), (0.3, -1, 0)])
def test_tilt_response_measures_the_tilt_about_any_axis(axis):
    tilts = pd.Series([0.0, 0.05, 0.1, 0.2], index=[0, 1, 2, 3])
    dots = dots_from_pose(np.array([flat_pose(0.8, t, axis) for t in tilts]), DOTS_IN_PLATE)
    out = E.tilt_response(table(dots, [0, 1, 2, 3]), tilts, SIDE)
    np.testing.assert_allclose(out["tilt_measured_rad"], tilts, atol=1e-7)
    np.testing.assert_allclose(out["rise_m"], SIDE * math.sqrt(2) * np.sin(tilts), atol=1e-12)
