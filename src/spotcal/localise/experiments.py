"""The thesis's still-plate experiments (§3.2.3, Fig. 13-18) as pure functions on tables.

Inputs are positions.csv / pose_positions.csv tables (metres, camera frame) and, for
Fig. 17-18, the ``height`` / ``tilt`` columns of poses.csv; outputs are the tables the
figures plot, in metres and radians.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .tables import DOTS, dots
from .thesis import weighted_mean

STILL_FRAMES = 30  # Fig. 13-16: 30 photos of a still plate


def still_frames(positions: pd.DataFrame, count: int = STILL_FRAMES) -> pd.DataFrame:
    """The first ``count`` frames of the pose with the most frames (the still plate)."""
    sizes = positions.groupby("pose", sort=True).size()
    pose = sizes.index[int(np.argmax(sizes.to_numpy()))]
    return positions[positions["pose"] == pose].sort_values("frame", kind="stable").head(count)


def scatter(frames: pd.DataFrame) -> pd.DataFrame:
    """Fig. 13: each dot's x, y, z minus its mean over the frames; one row per frame and dot."""
    p = dots(frames)
    offset = p - p.mean(axis=0)
    n = len(frames)
    return pd.DataFrame(
        {
            "frame": np.repeat(frames["frame"].to_numpy(), 4),
            "dot": np.tile(DOTS, n),
            "dx_m": offset[..., 0].ravel(),
            "dy_m": offset[..., 1].ravel(),
            "dz_m": offset[..., 2].ravel(),
        }
    )


def running_weighted_z(frames: pd.DataFrame) -> pd.DataFrame:
    """Fig. 14-16: eq. 34 mean of z over the first i frames minus that over all frames.

    The centre (the line in the figures) is the mean of the four dots (footnote 24).
    """
    z = dots(frames)[..., 2]
    g = frames["g"].to_numpy(float)
    final = weighted_mean(z, g)
    running = np.array([weighted_mean(z[:i], g[:i]) for i in range(1, len(z) + 1)]) - final
    table = pd.DataFrame(running, columns=[f"dz{j}_m" for j in DOTS])
    table.insert(0, "frames", np.arange(1, len(z) + 1))
    table["dz_centre_m"] = running.mean(axis=1)
    return table


def per_pose(poses_csv: pd.DataFrame, column: str) -> pd.Series:
    """A per-frame poses.csv column (``height``, ``tilt``) as one value per pose."""
    return poses_csv.groupby("pose", sort=True)[column].first()


def height_response(pose_positions: pd.DataFrame, height_m: pd.Series) -> pd.DataFrame:
    """Fig. 17: measured decrease of each dot's z (and the centre's Z) against the true rise.

    Changes are relative to the lowest pose (height 0 in poses.csv, the plate's first position).
    """
    table = pose_positions.set_index("pose").loc[height_m.index.intersection(pose_positions["pose"])]
    ref = table.loc[height_m.loc[table.index].idxmin()]
    out = pd.DataFrame({"pose": table.index, "height_m": height_m.loc[table.index].to_numpy()})
    for j in DOTS:
        out[f"dz{j}_m"] = (ref[f"z{j}"] - table[f"z{j}"]).to_numpy()
    out["dZ_m"] = (ref["Z"] - table["Z"]).to_numpy()
    return out.reset_index(drop=True)


def plate_normal(p: np.ndarray) -> np.ndarray:
    """Unit normal of the plate from its diagonals (the r3 of Appendix B, normalised)."""
    n = np.cross(p[:, 0] - p[:, 2], p[:, 1] - p[:, 3])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def tilt_response(pose_positions: pd.DataFrame, tilt_rad: pd.Series, side_m: float) -> pd.DataFrame:
    """Fig. 18: measured tilt against the true one.

    ``tilt_measured_rad`` is the angle between the plate's normal and its normal at the
    flattest pose; ``rise13_m``/``rise24_m`` are the changes of z3 − z1 and z4 − z2 (the
    height differences of opposite dots the thesis plots); their root-sum-square, the rise
    along the steepest diagonal direction, is a√2·sin(tilt) for any tilt axis in the plate.
    """
    table = pose_positions.set_index("pose").loc[tilt_rad.index.intersection(pose_positions["pose"])]
    tilt = tilt_rad.loc[table.index].to_numpy(float)
    p = dots(table.reset_index())
    flat = int(np.argmin(np.abs(tilt)))
    normal = plate_normal(p)
    rise13 = (p[:, 2, 2] - p[:, 0, 2]) - (p[flat, 2, 2] - p[flat, 0, 2])
    rise24 = (p[:, 3, 2] - p[:, 1, 2]) - (p[flat, 3, 2] - p[flat, 1, 2])
    return pd.DataFrame(
        {
            "pose": table.index,
            "tilt_rad": tilt,
            "tilt_measured_rad": np.arccos(np.clip(normal @ normal[flat], -1, 1)),
            "rise13_m": rise13,
            "rise24_m": rise24,
            "rise_m": np.hypot(rise13, rise24),
            "rise_expected_m": side_m * math.sqrt(2) * np.abs(np.sin(tilt - tilt[flat])),
        }
    )
