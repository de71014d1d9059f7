"""The frames of a session: the rows of poses.csv, the arm pose of each, and its image file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..core.errors import SessionError
from ..core.io import check_regular_file
from ..core.robot import BUILTIN_URDFS, load_robot, urdf_path
from ..core.transforms import Transform
from .limits import (
    MAX_FRAME_BYTES,
    MAX_FRAME_PIXELS,
    MAX_FRAMES,
    MAX_POSES_CSV_BYTES,
    MAX_URDF_BYTES,
    check_ids,
    check_numbers,
    check_pixels,
    check_pose_count,
    lab_bounds,
    named_file,
    read_named_table,
)
from .model import BASE_COLUMNS, POSE_COLUMNS, RobotRef, Session, joint_columns

QUATERNION_TOLERANCE = 1e-3  # |q| further than this from 1 is a corrupt row, not rounding


def _read_table(path: Path) -> pd.DataFrame:
    # one row past the limit is enough to refuse a longer file without parsing all of it
    table = read_named_table(
        path,
        (),
        MAX_POSES_CSV_BYTES,
        MAX_FRAMES,
        "rows (frames)",
        empty="a header 'frame,pose,file,...' and one row per frame",
        comment=None,
        skipinitialspace=True,
    )
    missing = [c for c in BASE_COLUMNS if c not in table.columns]
    if missing:
        raise SessionError(path, f"missing column(s) {', '.join(missing)}; header is {', '.join(table.columns)}")
    if table.empty:
        raise SessionError(path, "no frames listed")
    check_pose_count(table, path)
    return table


def _check_rows(table: pd.DataFrame, path: Path, numeric: list[str], files_optional: bool = False) -> None:
    check_numbers(table, ["frame", "pose", *numeric], path, lab_bounds(c for c in POSE_COLUMNS[:3] if c in numeric))
    for col in ("frame", "pose"):
        table[col] = check_ids(table[col], col, path)
    dup = table["frame"].duplicated()
    if dup.any():
        row = int(np.flatnonzero(dup)[0])
        raise SessionError(path, f"duplicate frame id {table['frame'].iloc[row]}", row + 1)
    blank = blank_files(table)
    if blank.any() and not files_optional:
        raise SessionError(path, "empty 'file'", int(np.flatnonzero(blank)[0]) + 1)
    if blank.any():
        table["file"] = np.where(blank, "", table["file"].astype(str))


def blank_files(table: pd.DataFrame) -> pd.Series:
    """Rows without an image file (allowed where observations.csv gives the points)."""
    return table["file"].isna() | (table["file"].astype(str).str.strip() == "")


def _check_files(table: pd.DataFrame, folder: Path, path: Path) -> None:
    root = folder.resolve()
    for i, name in enumerate(table["file"].astype(str)):
        if not name:
            continue
        if "\0" in name:
            raise SessionError(path, "file name contains a NUL character", i + 1)
        target = (folder / name).resolve()
        if root not in target.parents:
            raise SessionError(path, f"file '{name}' lies outside the session folder", i + 1)


def _pose_columns(table: pd.DataFrame, path: Path) -> list[str]:
    """The numeric columns that give the arm pose; all seven of x..qw or none of them."""
    partial = [c for c in POSE_COLUMNS if c in table.columns]
    if partial and len(partial) < len(POSE_COLUMNS):
        missing = [c for c in POSE_COLUMNS if c not in table.columns]
        raise SessionError(path, f"pose columns {', '.join(partial)} without {', '.join(missing)}")
    return partial + joint_columns(table.columns)


def _effector_poses(table: pd.DataFrame, path: Path, robot: RobotRef | None, folder: Path) -> list[Transform] | None:
    joints = joint_columns(table.columns)
    has_pose = all(c in table.columns for c in POSE_COLUMNS)
    if has_pose:
        quat = table[["qx", "qy", "qz", "qw"]].to_numpy(float)
        norm = np.linalg.norm(quat, axis=1)
        bad = np.abs(norm - 1) > QUATERNION_TOLERANCE
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise SessionError(path, f"quaternion (qx,qy,qz,qw) has norm {norm[row]:.6f}, not 1", row + 1)
        xyz = table[["x", "y", "z"]].to_numpy(float)
        return [Transform.from_xyz_quat(p, q / np.linalg.norm(q), "effector", "base") for p, q in zip(xyz, quat)]
    if joints:
        if robot is None:
            raise SessionError(
                path, f"joint columns {', '.join(joints)} but session.yaml has no 'robot: {{urdf: ...}}'"
            )
        return _forward_kinematics(table, joints, path, robot, folder)
    return None


def _forward_kinematics(table, joints, path, robot_ref: RobotRef, folder: Path) -> list[Transform]:
    urdf = urdf_path(robot_ref.urdf, folder)
    if robot_ref.urdf not in BUILTIN_URDFS:
        named_file(folder, robot_ref.urdf, "robot/urdf", MAX_URDF_BYTES)
    try:
        robot = load_robot(str(urdf), robot_ref.frame)
    except (ValueError, RuntimeError) as exc:
        raise SessionError(urdf, f"cannot build the robot model ({exc})") from None
    if len(joints) != robot.dof:
        raise SessionError(path, f"{len(joints)} joint columns but {urdf.name} has {robot.dof} joints")
    q = table[joints].to_numpy(float)
    return [robot.effector_in_base(row) for row in q]


def read_frames_table(
    path: Path, folder: Path, robot: RobotRef | None, kind: str, known_columns, files_optional: bool = False
) -> tuple[pd.DataFrame, list[Transform] | None]:
    """poses.csv checked row by row, and the effector pose of every row (None without pose columns).

    ``files_optional``: a row may leave ``file`` empty (observations.csv has its points).
    """
    table = _read_table(path)
    known = [c for c in known_columns if c in table.columns]
    _check_rows(table, path, _pose_columns(table, path) + known, files_optional)
    _check_files(table, folder, path)
    effector = _effector_poses(table, path, robot, folder)
    if kind == "calibration" and effector is None:
        raise SessionError(path, "a calibration session needs x,y,z,qx,qy,qz,qw or q1..qN columns")
    return table, effector


# Last bytes of a complete file: PNG's IEND chunk, JPEG's end-of-image marker.
_PNG_END = b"\x00\x00\x00\x00IEND\xaeB`\x82"
_JPEG_END = b"\xff\xd9"
FRAME_COLUMNS = ["row", "frame", "file", "status", "message"]


COLOUR_MODES = ("RGB", "RGBA", "P")
# 8- and 16-bit grey as PIL names them: enough for targets without colour
GREY_MODES = ("L", "LA", "I", "I;16", "I;16B", "I;16L", "I;16N")


def frame_problem(path, size: tuple[int, int] | None, colour: bool = True) -> tuple[str, str] | None:
    """``(status, message)`` for an image that cannot be used, or None; cheap: no full decode.

    Checks that it is a regular file within `MAX_FRAME_BYTES` before opening it (a FIFO would
    block), then reads the header (format, size, colour mode: more than `MAX_FRAME_PIXELS` is
    refused, as is what PIL calls a decompression bomb) and the last bytes (truncation). Status is
    ``unreadable`` or ``wrong_size`` as in frames.csv (docs/outputs.md). ``size``: the (width,
    height) session.yaml says, None where it says none; ``colour`` False accepts greyscale and
    16-bit frames. Damage inside the compressed data is only found by decoding, which the
    detection stage does anyway.
    """
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    try:
        check_regular_file(path, MAX_FRAME_BYTES)
        with Image.open(path) as image:
            fmt, image_size, mode = image.format, image.size, image.mode
        with open(path, "rb") as fh:
            fh.seek(max(path.stat().st_size - 64, 0))
            tail = fh.read().rstrip(b"\x00")
    except SessionError as exc:
        return "unreadable", "image file not found" if exc.message == "file not found" else exc.message
    except Image.DecompressionBombError as exc:
        return "unreadable", f"image too large (more than the limit of {MAX_FRAME_PIXELS} pixels; {exc})"
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
        return "unreadable", f"not a readable PNG or JPEG image ({type(exc).__name__})"
    too_large = check_pixels(*image_size)
    if too_large:
        return "unreadable", f"image too large ({too_large})"
    if fmt not in ("PNG", "JPEG"):
        return "unreadable", f"{fmt} image; frames must be PNG or JPEG"
    if not tail.endswith(_PNG_END if fmt == "PNG" else _JPEG_END):
        return "unreadable", f"truncated {fmt} file (no end marker)"
    if mode not in COLOUR_MODES + (() if colour else GREY_MODES):
        return "unreadable", f"not an 8-bit colour image (mode {mode})" if colour else f"unsupported image mode {mode}"
    if size is not None and image_size != tuple(size):
        w, h = image_size
        return "wrong_size", f"image is {w}x{h}, session.yaml camera is {size[0]}x{size[1]}"
    return None


def check_frames(session: Session) -> pd.DataFrame:
    """One row per unusable frame: ``row`` (of poses.csv, from 1), ``frame, file, status, message``.

    A session with observations.csv reads no image, so it has none.
    """
    rows = []
    listed = [] if session.observations is not None else session.frames["file"]
    for i, (frame, name) in enumerate(zip(session.frames["frame"], listed)):
        found = frame_problem(session.folder / str(name), session.frame_size, session.target.colour)
        if found is not None:
            rows.append([i + 1, int(frame), str(name), *found])
    return pd.DataFrame(rows, columns=FRAME_COLUMNS)


def read_image_size(path) -> tuple[int, int] | None:
    """(width, height) from an image's header, or None when it cannot be read."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as image:
            return image.size
    except (FileNotFoundError, UnidentifiedImageError, OSError, ValueError):
        return None
