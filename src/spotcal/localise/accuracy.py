"""§3.2 against truth, side by side with IPPE-square and Appendix B, on the same frames."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..session.model import Session
from .pnp import appendix_b, dots_from_pose, ippe_square, rotation_error_deg
from .tables import DOTS, dots, pixels, pose_table
from .thesis import localise

M_TO_MM = 1e3


def estimates(session: Session, frames: pd.DataFrame, positions: pd.DataFrame) -> dict[str, tuple]:
    """method -> (dots (n, 4, 3) m, plate_in_camera (n, 4, 4) or None), for the frames of ``positions``."""
    camera, side = session.camera, session.plate.side_m
    px = pixels(frames)
    nm = dots(positions)
    plate = session.plate.dots_in_plate_m
    ippe = ippe_square(px, camera, side)
    both = localise(px, camera, side, starts="thesis+ippe").dots_m
    raw = localise(px, camera, side, undistort=False).dots_m
    return {
        "nm_thesis": (nm, appendix_b(nm, side)),
        "nm_thesis_no_distortion": (raw, None),
        "nm_thesis_ippe_starts": (both, None),
        "ippe_square": (dots_from_pose(ippe, plate), ippe),
        "appendix_b": (dots_from_pose(appendix_b(nm, side), plate), appendix_b(nm, side)),
    }


def frame_errors(session: Session, frames: pd.DataFrame, positions: pd.DataFrame, true_plate_in_camera) -> pd.DataFrame:
    """Per method and frame: distance (m), error of each dot and of the centre (mm), rotation error (deg).

    ``true_plate_in_camera``: (n, 4, 4), the true pose of each frame's plate. The rotation of
    ``nm_thesis`` is Appendix B's built from its dots (§3.2 itself gives no orientation).
    """
    truth = np.asarray(true_plate_in_camera, float)
    true_dots = dots_from_pose(truth, session.plate.dots_in_plate_m)
    parts = []
    for method, (est, pose) in estimates(session, frames, positions).items():
        err = np.linalg.norm(est - true_dots, axis=-1) * M_TO_MM
        table = pd.DataFrame(err, columns=[f"err{j}_mm" for j in DOTS])
        table.insert(0, "distance_m", np.linalg.norm(truth[:, :3, 3], axis=1))
        table.insert(0, "pose", positions["pose"].to_numpy())
        table.insert(0, "frame", positions["frame"].to_numpy())
        table.insert(0, "method", method)
        table["err_centre_mm"] = np.linalg.norm(est.mean(axis=1) - true_dots.mean(axis=1), axis=-1) * M_TO_MM
        table["rot_err_deg"] = rotation_error_deg(pose, truth) if pose is not None else np.nan
        parts.append(table)
    return pd.concat(parts, ignore_index=True)


def pose_errors(errors: pd.DataFrame) -> pd.DataFrame:
    """Per method and pose (sorted by distance): frames, distance, mean dot error, centre error (mm)."""
    cols = [f"err{j}_mm" for j in DOTS]
    summary = (
        errors.assign(err_dots_mm=errors[cols].mean(axis=1))
        .groupby(["method", "pose"], sort=True)
        .agg(
            frames=("frame", "size"),
            distance_m=("distance_m", "mean"),
            err_dots_mm=("err_dots_mm", "mean"),
            err_centre_mm=("err_centre_mm", "mean"),
            err_centre_max_mm=("err_centre_mm", "max"),
            rot_err_deg=("rot_err_deg", "mean"),
        )
        .reset_index()
    )
    return summary.sort_values(["method", "distance_m", "pose"], kind="stable").reset_index(drop=True)


def averaged_pose_errors(
    positions: pd.DataFrame, true_plate_in_camera_by_pose: dict, dots_in_plate_m, max_error: float
) -> pd.DataFrame:
    """The eq. 34 pose average of §3.2 against truth: pose, frames, distance_m, err1..4_mm, err_centre_mm."""
    table = pose_table(positions, max_error)
    truth = np.array([true_plate_in_camera_by_pose[p] for p in table["pose"]]).reshape(-1, 4, 4)
    true_dots = dots_from_pose(truth, dots_in_plate_m)
    est = dots(table)
    out = table[["pose", "frames"]].copy()
    out["distance_m"] = np.linalg.norm(truth[:, :3, 3], axis=1)
    for j in DOTS:
        out[f"err{j}_mm"] = np.linalg.norm(est[:, j - 1] - true_dots[:, j - 1], axis=-1) * M_TO_MM
    out["err_centre_mm"] = np.linalg.norm(table[["X", "Y", "Z"]].to_numpy() - true_dots.mean(axis=1), axis=-1) * M_TO_MM
    return out.sort_values(["distance_m", "pose"], kind="stable").reset_index(drop=True)
