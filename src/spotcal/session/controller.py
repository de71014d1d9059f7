"""Robot poses as controllers and their tools write them: one pose per line of a text file, the
position in mm or m and the rotation in a named convention (`spotcal.core.rotations`).

Lines are split at white space, commas, semicolons and brackets, so ``X Y Z A B C`` columns, CSV
and ABB's ``[[x,y,z],[q1,q2,q3,q4]]`` all read the same; blank lines and lines starting with
``#``, ``;``, ``!`` or ``//`` are comments. The columns are named by the file's first line (a
header) or by ``columns`` for a file without one: ``x, y, z``, the convention's numbers (its names
with or without the unit, e.g. ``a`` or ``a_deg``), optionally ``file`` (the image of that line)
and ``pose`` (lines with the same value are frames of one arm pose); any other name, e.g. ``-``,
is a column to skip. Errors name the file and its line.

``matrix`` and ``matrix-colmajor`` (`MATRIX`) read a whole pose per line instead: 12 numbers (the
top three rows of the 4x4 ``effector_in_base``) or 16 (all four), row by row or column by column,
with no header and no columns to name. Each line is checked before it is used: the last row, where
given, must be 0 0 0 1 and the rotation block orthonormal with determinant +1 (`ORTHONORMAL`); a
line that passes only when read in the other order is refused with that order named.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core import rotations
from ..core.errors import SessionError
from ..core.io import read_yaml
from ..core.transforms import Transform

UNITS_M = {"mm": 1e-3, "m": 1.0}
POSE_IS = ("effector_in_base", "base_in_effector")
POSITION = ("x", "y", "z")
OPTIONAL = ("file", "pose")
COMMENTS = ("#", ";", "!", "//")
_SPLIT = re.compile(r"[\s,;\[\]{}()]+")
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")
# --rotation names of a pose written as a matrix: name -> (the order of its numbers, 4x4 from them)
MATRIX = {
    "matrix": ("row-major", lambda v: v.reshape(-1, 4)),
    "matrix-colmajor": ("column-major", lambda v: v.reshape(4, -1).T),
}
MATRIX_SIZES = (12, 16)  # 3 rows of 4 (the last row implied), or the whole 4x4
ORTHONORMAL = 1e-6  # |R^T R - I|, or the last row off 0 0 0 1, beyond this: not a pose, whatever the rounding
ROTATIONS = (*rotations.CONVENTIONS, *MATRIX)  # every --rotation a pose file may use
POSE_FORMAT = "pose_format.yaml"  # an imported session's: how its controller writes poses (plan.csv writes so too)


@dataclass(frozen=True)
class PoseFormat:
    """How a file writes a pose: position unit, rotation convention, direction, column names."""

    units: str
    rotation: str
    pose_is: str = "effector_in_base"
    columns: tuple[str, ...] | None = None  # None: the first line is a header


@dataclass
class Readings:
    """The poses of a file, in file order, with the line each came from."""

    effector_in_base: list[Transform]
    lines: list[int]
    files: list[str] | None  # the ``file`` column, where there is one
    poses: list[str] | None  # the ``pose`` column, where there is one


def rotation_names(convention: str) -> list[tuple[str, ...]]:
    """For each number of ``convention``, the column names that mean it (with and without the unit)."""
    return [(re.sub(r"_(deg|rad)$", "", name), name) for name in rotations.columns(convention)]


def _content_lines(path: Path) -> list[tuple[int, list[str]]]:
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SessionError(path, "file not found") from None
    except OSError as exc:
        raise SessionError(path, f"cannot read ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:  # controllers write their own code pages; numbers are ASCII in all of them
        text = raw.decode("latin-1")
    lines = []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if stripped and not stripped.startswith(COMMENTS):
            lines.append((number, [t for t in _SPLIT.split(stripped) if t]))
    if not lines:
        raise SessionError(path, "no poses: the file has no lines other than comments")
    return lines


def _roles(names: list[str], fmt: PoseFormat, path: Path, line: int | None) -> dict[str, int]:
    """role (x, y, z, the rotation's numbers by their bare name, file, pose) -> column index."""
    wanted = [(r, (r,)) for r in POSITION] + [(names_[0], names_) for names_ in rotation_names(fmt.rotation)]
    wanted += [(r, (r,)) for r in OPTIONAL]
    found = {}
    for role, aliases in wanted:
        at = [i for i, name in enumerate(names) if name.lower() in aliases]
        if len(at) > 1:
            raise SessionError(path, f"column {role!r} named {len(at)} times in {', '.join(names)}", line)
        if at:
            found[role] = at[0]
    missing = [role for role, _ in wanted if role not in found and role not in OPTIONAL]
    if missing:
        bare = ", ".join(aliases[0] for _, aliases in wanted[3:-2])
        unit = ", ".join(aliases[-1] for _, aliases in wanted[3:-2])
        raise SessionError(
            path,
            f"no column {', '.join(missing)} among {', '.join(names)}; {fmt.rotation} needs x, y, z and {bare}"
            + (f" (or {unit})" if unit != bare else "")
            + ("" if fmt.columns else " (give --columns for a file without a header)"),
            line,
        )
    return found


def _number(token: str, name: str, path: Path, line: int) -> float:
    try:
        value = float(token)
    except ValueError:
        raise SessionError(path, f"column {name!r} is {token!r}, not a number", line) from None
    if not math.isfinite(value):
        raise SessionError(path, f"column {name!r} is {token!r}, not a finite number", line)
    return value


def _is_header(tokens: list[str], numeric: list[int]) -> bool:
    try:
        [float(tokens[i]) for i in numeric if i < len(tokens)]
    except ValueError:
        return True
    return False


def _pose(values: np.ndarray, fmt: PoseFormat, path: Path, line: int) -> Transform:
    try:
        rotation = rotations.to_matrices(values[3:], fmt.rotation)[0]
    except ValueError as exc:  # one line at a time, so the quaternion's number among the lines is always 1
        reason = re.sub(r"^quaternion 1 ", "quaternion ", str(exc))
        written = " ".join(f"{v:g}" for v in values[3:])
        raise SessionError(path, f"{fmt.rotation} rotation {written}: {reason}", line) from None
    return _placed(rotation, values[:3], fmt)


def _placed(rotation: np.ndarray, position: np.ndarray, fmt: PoseFormat) -> Transform:
    """``effector_in_base`` (metres) from a line's rotation and position, in ``fmt``'s unit and direction."""
    child, parent = fmt.pose_is.split("_in_")
    pose = Transform.from_rotation_translation(rotation, position * UNITS_M[fmt.units], child, parent)
    return pose if fmt.pose_is == "effector_in_base" else pose.inverse()


def written(effector_in_base: Transform, fmt: PoseFormat) -> dict:
    """The pose as a line of ``fmt`` would write it (`_placed` undone), as ``controller_<name>``
    columns: the position in its unit (``x_mm`` or ``x_m``), then the rotation's numbers by the
    convention's names, or the rotation block of the 4x4 (``m<row><column>``) for a `MATRIX` format."""
    pose = effector_in_base if fmt.pose_is == "effector_in_base" else effector_in_base.inverse()
    position = {f"{a}_{fmt.units}": v / UNITS_M[fmt.units] for a, v in zip(POSITION, pose.translation_m)}
    if fmt.rotation in MATRIX:
        rotation = {f"m{r}{c}": pose.matrix[r, c] for r in range(3) for c in range(3)}
    else:
        numbers = rotations.from_matrices(pose.rotation, fmt.rotation)[0]
        rotation = dict(zip(rotations.columns(fmt.rotation), numbers))
    return {f"controller_{name}": value for name, value in {**position, **rotation}.items()}


def recorded_format(folder) -> PoseFormat | None:
    """How the controller whose pose file this session was imported from writes a pose
    (`POSE_FORMAT`), None for a session not so imported."""
    path = Path(folder) / POSE_FORMAT
    if not path.is_file():
        return None
    doc = read_yaml(path)
    try:
        fmt = PoseFormat(str(doc["units"]), str(doc["rotation"]), str(doc["pose_is"]))
    except (KeyError, TypeError):
        raise SessionError(path, "expected units, rotation and pose_is (written by spotcal import)") from None
    if fmt.units not in UNITS_M or fmt.rotation not in ROTATIONS or fmt.pose_is not in POSE_IS:
        raise SessionError(path, f"units {fmt.units!r}, rotation {fmt.rotation!r} or pose_is {fmt.pose_is!r} unknown")
    return fmt


def _matrix_problem(values: np.ndarray, rotation: str) -> str | None:
    """Why the numbers of a line, read as ``rotation`` (a `MATRIX` name), are not a pose; None if they are."""
    matrix = MATRIX[rotation][1](values)
    if len(matrix) == 4 and np.abs(matrix[3] - [0, 0, 0, 1]).max() > ORTHONORMAL:
        return f"the last row is {' '.join(f'{v:g}' for v in matrix[3])}, not 0 0 0 1"
    block = matrix[:3, :3]
    error = np.abs(block.T @ block - np.eye(3)).max()
    if error > ORTHONORMAL:
        return f"the rotation block is not orthonormal (|R^T R - I| up to {error:.2g}, more than {ORTHONORMAL:g})"
    if np.linalg.det(block) < 0:
        return "the rotation block has determinant -1: a reflection, not a rotation"
    return None


def _matrix_pose(tokens: list[str], fmt: PoseFormat, path: Path, line: int, count: int) -> Transform:
    """One line of a `MATRIX` file: 12 or 16 numbers in ``fmt.rotation``'s order."""
    order = MATRIX[fmt.rotation][0]
    if len(tokens) not in MATRIX_SIZES:
        raise SessionError(
            path, f"{len(tokens)} values: --rotation {fmt.rotation} needs 12 (3 rows of 4) or 16 (4x4), {order}", line
        )
    if len(tokens) != count:
        raise SessionError(path, f"{len(tokens)} values, but the first pose line has {count}: one size per file", line)
    at = MATRIX[fmt.rotation][1](np.arange(len(tokens)))  # where each number goes: named M<row><column>
    names = {int(at[r, c]): f"M{r + 1}{c + 1}" for r in range(at.shape[0]) for c in range(4)}
    values = np.array([_number(token, names[k], path, line) for k, token in enumerate(tokens)])
    problem = _matrix_problem(values, fmt.rotation)
    if problem:
        other = next(name for name in MATRIX if name != fmt.rotation)
        if _matrix_problem(values, other) is None:
            problem += f"; it looks {MATRIX[other][0]}: use --rotation {other}"
        raise SessionError(path, f"{order} {len(tokens)}-number matrix: {problem}", line)
    matrix = MATRIX[fmt.rotation][1](values)
    # the rotation nearest the block (through its quaternion, as poses.csv will store it)
    rotation = rotations.to_matrices(rotations.from_matrices(matrix[:3, :3], "quat-xyzw"), "quat-xyzw")[0]
    return _placed(rotation, matrix[:3, 3], fmt)


def _read_matrices(path: Path, fmt: PoseFormat) -> Readings:
    if fmt.columns:
        raise SessionError(path, f"--rotation {fmt.rotation} reads whole lines of numbers: drop --columns")
    lines = _content_lines(path)
    count = len(lines[0][1])
    poses = [_matrix_pose(tokens, fmt, path, line, count) for line, tokens in lines]
    return Readings(poses, [line for line, _ in lines], None, None)


def read_poses(path, fmt: PoseFormat) -> Readings:
    """The poses of the file at ``path`` as ``effector_in_base``, metres."""
    path = Path(path)
    if fmt.rotation in MATRIX:
        return _read_matrices(path, fmt)
    lines = _content_lines(path)
    names = list(fmt.columns) if fmt.columns else lines[0][1]
    roles = _roles(names, fmt, path, None if fmt.columns else lines[0][0])
    numeric = [roles[r] for r in POSITION] + [roles[n[0]] for n in rotation_names(fmt.rotation)]
    if not fmt.columns or _is_header(lines[0][1], numeric):
        lines = lines[1:]
    if not lines:
        raise SessionError(path, "no poses: only a header")
    poses, numbers, text = [], [], {r: [] for r in OPTIONAL if r in roles}
    for line, tokens in lines:
        if len(tokens) != len(names):
            raise SessionError(path, f"{len(tokens)} values, expected {len(names)} ({', '.join(names)})", line)
        values = np.array([_number(tokens[i], names[i], path, line) for i in numeric])
        poses.append(_pose(values, fmt, path, line))
        numbers.append(line)
        for role, column in text.items():
            column.append(tokens[roles[role]])
    return Readings(poses, numbers, text.get("file"), text.get("pose"))


def _natural(name: str) -> list:
    """Sort key that puts frame_2.png before frame_10.png."""
    return [int(part) if part.isdigit() else part.lower() for part in re.split(r"(\d+)", name)]


def list_images(folder) -> tuple[list[str], list[str]]:
    """``(image names, other names)`` of the files directly in ``folder``, in natural order."""
    folder = Path(folder)
    if not folder.is_dir():
        raise SessionError(folder, "not a folder of images")
    names = sorted((p.name for p in folder.iterdir() if p.is_file() and not p.name.startswith(".")), key=_natural)
    images = [n for n in names if n.lower().endswith(IMAGE_SUFFIXES)]
    return images, [n for n in names if n not in images]
