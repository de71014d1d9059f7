"""observations.csv of a ``spotcal-session/2`` session: target points already found by another tool.

``frame, point, u, v`` (pixels where the point appears) and optionally ``x, y, z`` (the point in
the camera frame, metres, from a 3-D camera); one row per point seen in a frame. With it the
detect stage reads no image: frames.csv and points.csv come from here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..core.errors import SessionError
from .limits import (
    MAX_OBSERVATIONS,
    MAX_OBSERVATIONS_BYTES,
    check_ids,
    check_numbers,
    lab_bounds,
    pixel_bounds,
    read_named_table,
)

COLUMNS = ["frame", "point", "u", "v"]
XYZ = ["x", "y", "z"]


def _first(mask) -> int:
    return int(np.flatnonzero(np.asarray(mask))[0]) + 1


def read_observations(
    path, frames: pd.DataFrame, point_count: int, size: tuple[int, int] | None = None
) -> pd.DataFrame:
    """The checked table ``frame, pose, point, u, v[, x, y, z]`` sorted by frame and point.

    ``path``: observations.csv as `spotcal.session.limits.named_file` found it; ``frames``: the
    session's poses.csv rows (``frame``, ``pose``); ``point_count``: the target's points, ids
    0..point_count-1; ``size``: the image's (width, height) where known, which u, v must lie in
    (with `PIXEL_MARGIN` around it). x, y, z lie within `MAX_LAB_M`. Rows are counted from 1
    after the header in every message.
    """
    path = Path(path)
    table = read_named_table(
        path, COLUMNS, MAX_OBSERVATIONS_BYTES, MAX_OBSERVATIONS, hint="session.yaml 'observations' names it"
    )
    has_xyz = [c for c in XYZ if c in table.columns]
    if has_xyz and len(has_xyz) < 3:
        raise SessionError(path, f"columns {', '.join(has_xyz)} without the rest of x, y, z")
    check_numbers(table, COLUMNS, path, pixel_bounds(size))
    check_numbers(table, has_xyz, path, lab_bounds(has_xyz), allow_missing=True)
    for col in ("frame", "point"):
        table[col] = check_ids(table[col], col, path)
    unknown = ~table["frame"].isin(frames["frame"])
    if unknown.any():
        raise SessionError(
            path, f"frame {table['frame'].iloc[_first(unknown) - 1]} is not in poses.csv", _first(unknown)
        )
    outside = (table["point"] < 0) | (table["point"] >= point_count)
    if outside.any():
        raise SessionError(
            path,
            f"point {table['point'].iloc[_first(outside) - 1]}: the target's points are 0..{point_count - 1}",
            _first(outside),
        )
    twice = table.duplicated(["frame", "point"])
    if twice.any():
        row = table.iloc[_first(twice) - 1]
        raise SessionError(
            path, f"point {int(row['point'])} of frame {int(row['frame'])} is given twice", _first(twice)
        )
    if has_xyz:
        some = table[XYZ].notna().sum(axis=1)
        partial = (some > 0) & (some < 3)
        if partial.any():
            raise SessionError(path, "x, y, z must be all given or all empty in a row", _first(partial))
    table = table.merge(frames[["frame", "pose"]], on="frame", how="left")
    table = table[["frame", "pose", "point", "u", "v", *(XYZ if has_xyz else [])]]
    return table.sort_values(["frame", "point"], kind="stable").reset_index(drop=True)
