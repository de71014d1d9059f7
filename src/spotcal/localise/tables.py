"""frames.csv in, positions.csv and pose_positions.csv out (docs/outputs.md)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..core.errors import SessionError
from ..core.tables import read_csv_checked
from ..session.model import Session
from .thesis import Localised, localise, weighted_mean

DOTS = (1, 2, 3, 4)
PIXEL_COLUMNS = [f"{c}{j}" for j in DOTS for c in ("u", "v")]
DOT_COLUMNS = [f"{c}{j}" for j in DOTS for c in ("x", "y", "z")]
MIN_DOT_GAP_PX = 1.0


def read_ok_frames(path) -> pd.DataFrame:
    """The frames of frames.csv with status ``ok``, sorted by frame; pixels checked to be numbers."""
    path = Path(path)
    table = read_csv_checked(path, ["frame", "pose", "status", *PIXEL_COLUMNS], "run the detect stage first")
    table = table.reset_index(names="row")
    ok = table[table["status"] == "ok"].copy()
    for col in ["frame", "pose", *PIXEL_COLUMNS]:
        values = pd.to_numeric(ok[col], errors="coerce")
        bad = ~np.isfinite(values.to_numpy(float))
        if bad.any():
            row = int(ok["row"].iloc[np.flatnonzero(bad)[0]]) + 1
            raise SessionError(path, f"frame marked ok but column '{col}' is not a finite number", row)
        ok[col] = values
    ok[["frame", "pose"]] = ok[["frame", "pose"]].astype(int)
    _check_distinct(ok, path)
    return ok.sort_values("frame", kind="stable").reset_index(drop=True)


def _check_distinct(ok: pd.DataFrame, path: Path) -> None:
    """Two dots on one pixel leave §3.2 without a plate (eq. 27 divides by their distance)."""
    px = pixels(ok)
    gaps = np.linalg.norm(px[:, :, None] - px[:, None], axis=-1) + np.eye(4) * MIN_DOT_GAP_PX
    bad = (gaps < MIN_DOT_GAP_PX).any(axis=(1, 2))
    if bad.any():
        row = int(ok["row"].iloc[np.flatnonzero(bad)[0]]) + 1
        raise SessionError(path, f"frame marked ok but two of its dots are less than {MIN_DOT_GAP_PX} px apart", row)


def pixels(frames: pd.DataFrame) -> np.ndarray:
    """(n, 4, 2) dot pixels, dots 1..4."""
    return frames[PIXEL_COLUMNS].to_numpy(float).reshape(-1, 4, 2)


def positions_table(frames: pd.DataFrame, result: Localised) -> pd.DataFrame:
    """positions.csv: frame, pose, x1..z4 (metres, camera frame), g (cm⁴), error (cm²)."""
    table = pd.DataFrame(result.dots_m.reshape(-1, 12), columns=DOT_COLUMNS)
    table.insert(0, "pose", frames["pose"].to_numpy())
    table.insert(0, "frame", frames["frame"].to_numpy())
    table["g"], table["error"] = result.g, result.error
    return table


def localise_session(
    session: Session, frames: pd.DataFrame, undistort: bool = True, starts: str = "thesis"
) -> pd.DataFrame:
    """§3.2 on every ok frame of a session."""
    result = localise(pixels(frames), session.camera, session.plate.side_m, undistort=undistort, starts=starts)
    return positions_table(frames, result)


def dots(positions: pd.DataFrame) -> np.ndarray:
    """(n, 4, 3) dot positions from a positions-like table."""
    return positions[DOT_COLUMNS].to_numpy(float).reshape(-1, 4, 3)


def pose_table(positions: pd.DataFrame, max_error: float) -> pd.DataFrame:
    """pose_positions.csv: eq. 34 over each pose's frames with error ≤ ``max_error`` (cm²).

    The thesis counts a photo as good only below ``max_error`` (Table 3), so the others
    are left out; a pose with none is left out. ``g_max``, ``error_max``: the pose's
    final error, max g (§3.2.2).
    """
    rows = []
    good = positions[positions["error"] <= max_error]
    for pose, group in good.groupby("pose", sort=True):
        mean = weighted_mean(dots(group), group["g"].to_numpy())
        rows.append([pose, len(group), *mean.ravel(), *mean.mean(axis=0), group["g"].max(), group["error"].max()])
    columns = ["pose", "frames", *DOT_COLUMNS, "X", "Y", "Z", "g_max", "error_max"]
    table = pd.DataFrame(rows, columns=columns)
    return table.astype({"pose": int, "frames": int})
