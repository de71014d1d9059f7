"""What ``spotcal-session/2`` adds to session.yaml (docs/session-format.md): the setup, the target, the
camera that may be left to be estimated, the pre-detected observations and the intrinsics' model.

Each problem is a `SessionError` naming session.yaml (or the file it points to) and the key.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.camera import DISTORTION, Camera
from ..core.errors import SessionError
from ..core.transforms import Transform
from .limits import (
    MAX_TARGET_POINTS,
    MAX_TARGET_POINTS_BYTES,
    check_numbers,
    lab_bounds,
    named_file,
    read_named_table,
)
from .targets import (
    MOUNT_KEY,
    MOUNT_PARENT,
    Target,
    asymmetric_circles_points_m,
    charuco_board,
    charuco_points_m,
    chessboard_colours_break_half_turn,
    chessboard_points_m,
    dictionary_size,
    known_dictionaries,
    mount_placeholder,
    point_symmetries,
)

ONLY_2 = ("setup", "target", "observations", "intrinsics")  # keys a /1 session.yaml may not have
CAMERA_KEYS = ("width", "height", "fx", "fy", "cx", "cy", "dist")
# type -> (keys it needs, keys it may have) besides type, mount_known and the mount
TARGET_KEYS = {
    "four_dots": ((), ("side",)),
    "chessboard": (("pattern", "square"), ()),
    "charuco": (("pattern", "square", "marker", "dictionary"), ("legacy",)),
    "circles": (("pattern", "spacing"), ()),
    "asymmetric_circles": (("pattern", "spacing"), ()),
    "points": (("points",), ()),
}
COMMON_KEYS = ("type", "mount_known", "in_effector", "in_base")
MIN_POINTS = 4  # a pose from one view needs at least four points; one point alone is a one-point target


def refuse_other_format_keys(doc: dict, path: Path) -> None:
    """/1 files keep their meaning: the /2 keys there, or ``plate`` in a /2 file, are named."""
    if doc["format"] == "spotcal-session/1":
        extra = [k for k in ONLY_2 if k in doc]
        if extra:
            raise SessionError(path, f"{', '.join(extra)}: only in 'format: spotcal-session/2'")
    elif "plate" in doc:
        raise SessionError(
            path, "plate: in spotcal-session/2 the plate is 'target: {type: four_dots, side, in_effector, mount_known}'"
        )


def setup_of(doc: dict) -> str:
    return doc.get("setup", "eye_to_hand")


def _matrix(spec, child: str, parent: str, path: Path, where: str) -> Transform:
    if not np.isfinite(np.asarray(spec, dtype=float)).all():
        raise SessionError(path, f"{where}: not all entries are finite numbers")
    try:
        return Transform.from_matrix(spec, child, parent)
    except ValueError as exc:
        raise SessionError(path, f"{where}: {exc}") from None


def check_target_keys(spec: dict, setup: str, path: Path) -> None:
    kind = spec["type"]
    needed, optional = TARGET_KEYS[kind]
    missing = [k for k in needed if k not in spec]
    if missing:
        raise SessionError(path, f"target: a {kind} target needs {', '.join(missing)}")
    unused = sorted(set(spec) - set(COMMON_KEYS) - set(needed) - set(optional))
    if unused:
        raise SessionError(path, f"target/{unused[0]}: not a setting of a {kind} target")
    wrong = MOUNT_KEY["eye_in_hand" if setup == "eye_to_hand" else "eye_to_hand"]
    if wrong in spec:
        place = "on the effector" if setup == "eye_to_hand" else "in the base"
        raise SessionError(path, f"target/{wrong}: an {setup} target is fixed {place}; give {MOUNT_KEY[setup]}")


def _mount(spec: dict, setup: str, path: Path) -> tuple[Transform, bool, bool]:
    """(mount, mount_known, mount_stated) of a board or points target."""
    key = MOUNT_KEY[setup]
    stated = key in spec
    known = bool(spec.get("mount_known", False))
    if known and not stated:
        raise SessionError(path, f"target/mount_known: true, but no target/{key} states the mount")
    if not stated:
        return mount_placeholder(setup), False, False
    return _matrix(spec[key], "target", MOUNT_PARENT[setup], path, f"target/{key}"), known, True


def _charuco(spec: dict, path: Path) -> np.ndarray:
    if spec["marker"] >= spec["square"]:
        raise SessionError(path, f"target/marker: {spec['marker']} m is not smaller than the square {spec['square']} m")
    if spec["dictionary"] not in known_dictionaries():
        raise SessionError(path, f"target/dictionary: unknown {spec['dictionary']!r}; OpenCV has DICT_4X4_50 ... ")
    cols, rows = spec["pattern"]
    needed = (cols + 1) * (rows + 1) // 2
    if needed > dictionary_size(spec["dictionary"]):
        raise SessionError(
            path, f"target: {cols + 1}x{rows + 1} squares need {needed} markers, {spec['dictionary']} has fewer"
        )
    board = charuco_board(
        spec["pattern"], spec["square"], spec["marker"], spec["dictionary"], spec.get("legacy", False)
    )
    return charuco_points_m(board)


def read_target_points(path: Path) -> np.ndarray:
    """target_points.csv (as `spotcal.session.limits.named_file` found it): ``point,x,y,z``
    (metres, within `MAX_LAB_M`), points 0..M-1 once each, in any order."""
    table = read_named_table(path, ["point", "x", "y", "z"], MAX_TARGET_POINTS_BYTES, MAX_TARGET_POINTS)
    check_numbers(table, ["point"], path)
    check_numbers(table, ["x", "y", "z"], path, lab_bounds(["x", "y", "z"]))
    ids = table["point"].to_numpy()
    wrong = np.flatnonzero((ids != np.round(ids)) | (ids < 0) | (ids >= len(ids)) | table["point"].duplicated())
    if len(wrong):
        raise SessionError(
            path,
            f"point {table['point'].iloc[wrong[0]]:g}: ids must be 0..{len(ids) - 1}, each once",
            int(wrong[0]) + 1,
        )
    if 1 < len(ids) < MIN_POINTS:
        raise SessionError(
            path, f"{len(ids)} points; a target needs one (seen by a 3-D camera) or at least {MIN_POINTS}"
        )
    return table.sort_values("point")[["x", "y", "z"]].to_numpy(float)


def _points(spec: dict, folder: Path, path: Path) -> tuple[np.ndarray, Path | None]:
    kind = spec["type"]
    if kind == "points":
        points_file = named_file(folder, spec["points"], "target/points", MAX_TARGET_POINTS_BYTES)
        return read_target_points(points_file), points_file
    if kind == "chessboard":
        return chessboard_points_m(spec["pattern"], spec["square"]), None
    if kind == "charuco":
        return _charuco(spec, path), None
    if kind == "circles":
        return chessboard_points_m(spec["pattern"], spec["spacing"]), None
    return asymmetric_circles_points_m(spec["pattern"], spec["spacing"]), None


def board_target(doc: dict, folder: Path, path: Path) -> Target:
    """The ``target`` block of a /2 session whose target is not the four-dot plate."""
    spec, setup = doc["target"], setup_of(doc)
    check_target_keys(spec, setup, path)
    points, points_file = _points(spec, folder, path)
    mount, known, stated = _mount(spec, setup, path)
    pattern = tuple(spec["pattern"]) if "pattern" in spec else None
    target = Target(
        spec["type"],
        points,
        mount,
        known,
        stated,
        pattern,
        spec.get("square"),
        spec.get("marker"),
        spec.get("dictionary"),
        bool(spec.get("legacy", False)),
        spec.get("spacing"),
        points_file,
    )
    if "observations" not in doc:
        check_numbering_can_be_fixed(target, path)
    return target


def check_numbering_can_be_fixed(target: Target, path: Path) -> None:
    """Refuse imaged boards whose numbering no cue can pin to the physical board.

    A quarter-turn symmetric grid (cols = rows) has four numberings no view tells apart; a
    half-turn symmetric one (a chessboard with cols + rows even, a circle grid) is numbered
    consistently from the robot motion (`spotcal.detect.numbering`), but which end is point 0 stays
    open, so its mount cannot be known.
    """
    if not target.imaged:
        return
    turns = point_symmetries(target.points_m)
    if "quarter_turn" in turns:
        raise SessionError(
            path,
            f"target/pattern: {list(target.pattern)} looks the same turned a quarter turn; no view can "
            "tell its numberings apart: use cols != rows",
        )
    symmetric = "half_turn" in turns and not (
        target.type == "chessboard" and chessboard_colours_break_half_turn(target.pattern)
    )
    if symmetric and target.mount_known:
        raise SessionError(
            path,
            f"target/mount_known: a {target.type} {list(target.pattern)} looks the same turned half a turn, "
            "so which end is point 0 is arbitrary and the mount cannot be known",
        )


def camera_2(doc: dict, estimable: bool, path: Path) -> tuple[Camera | None, tuple[int, int] | None]:
    """(camera, image_size): a full camera; or, for a target the intrinsics can be estimated from
    (``estimable``: planar, not the four dots), None and the stated size, if any."""
    spec = doc.get("camera")
    if spec is not None and set(CAMERA_KEYS) <= set(spec):
        return Camera(**{**spec, "dist": tuple(spec["dist"])}), None
    if not estimable:
        missing = [k for k in CAMERA_KEYS if k not in (spec or {})]
        raise SessionError(
            path, f"camera: missing {', '.join(missing)}; intrinsics are estimated only from planar board targets"
        )
    if spec is not None and set(spec) != {"width", "height"}:
        missing = [k for k in CAMERA_KEYS if k not in spec]
        raise SessionError(
            path, f"camera: missing {', '.join(missing)}; give all, or only width and height to estimate"
        )
    return None, (int(spec["width"]), int(spec["height"])) if spec else None


def distortion_of(doc: dict, path: Path) -> tuple[str, ...]:
    wanted = tuple(doc.get("intrinsics", {}).get("distortion", DISTORTION))
    if ("p1" in wanted) != ("p2" in wanted):
        raise SessionError(path, "intrinsics/distortion: p1 and p2 are estimated together or not at all")
    return tuple(k for k in DISTORTION if k in wanted)


def check_setup(doc: dict, target_type: str, path: Path) -> None:
    kind = doc.get("kind", "calibration")
    if target_type != "four_dots" and kind != "calibration":
        raise SessionError(path, f"kind: {kind} sessions are the four-dot plate's (thesis §3.3), not a {target_type}'s")
    if target_type == "four_dots" and setup_of(doc) != "eye_to_hand":
        raise SessionError(path, "setup: the four-dot plate is held by the arm (eye_to_hand only)")
    if target_type == "four_dots" and set(doc) & {"observations", "intrinsics"}:
        raise SessionError(path, "observations, intrinsics: not for the four_dots target (its detector reads images)")
    if target_type != "four_dots" and ("detection" in doc or "capture" in doc):
        key = "detection" if "detection" in doc else "capture"
        raise SessionError(path, f"{key}: settings of the four-dot detector, not of a {target_type} target")
