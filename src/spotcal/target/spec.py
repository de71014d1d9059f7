"""A target to print, as session.yaml's ``target:`` block (docs/session-format.md): from the command
line or from a session folder's session.yaml, checked as the loader checks it, and described in words."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from ..core.errors import SessionError
from ..core.io import read_yaml
from ..session import format2
from ..session.limits import MAX_SESSION_YAML_BYTES, MAX_SESSION_YAML_VALUES, session_file
from ..session.load import validate_session_yaml
from ..session.model import FORMAT, FORMAT_2, Detection, Plate, four_dot_target
from ..session.targets import MOUNT_KEY, Target

CLI = Path("(command line)")
# The block's keys in the order session-format.md lists them
BLOCK_KEYS = ("type", "pattern", "square", "marker", "dictionary", "legacy", "spacing", "side")
MOUNT_WORDS = {"in_effector": "target_in_effector", "in_base": "target_in_base, the target fixed"}


def spec_from_session(folder: Path) -> tuple[dict, str]:
    """(target block, setup) of ``folder/session.yaml``; a /1 file's plate as the /2 four_dots block."""
    path = session_file(Path(folder), "session.yaml")
    doc = validate_session_yaml(read_yaml(path, MAX_SESSION_YAML_BYTES, MAX_SESSION_YAML_VALUES), path)
    if doc["format"] == FORMAT:
        return {"type": "four_dots", "side": doc.get("plate", {}).get("side", Plate().side_m)}, "eye_to_hand"
    spec = {k: v for k, v in doc.get("target", {"type": "four_dots"}).items() if k in BLOCK_KEYS}
    return spec, format2.setup_of(doc)


def checked_target(spec: dict, setup: str = "eye_to_hand", where: Path = CLI) -> Target:
    """The `Target` the loader would make of ``spec``; a `SessionError` naming ``where`` otherwise."""
    validate_session_yaml({"format": FORMAT_2, "setup": setup, "target": spec}, where)
    if spec["type"] == "points":
        raise SessionError(where, "target: a 'points' target is an object of your own; spotcal prints only boards")
    if spec["type"] == "four_dots":
        format2.check_setup({"setup": setup}, "four_dots", where)
        format2.check_target_keys(spec, setup, where)
        return four_dot_target(Plate(side_m=float(spec.get("side", Plate().side_m))))
    return format2.board_target({"target": spec, "setup": setup}, where.parent, where)


def block_text(spec: dict, setup: str) -> str:
    """The session.yaml lines to paste: setup and target, with the mount left for the user to state."""
    block = {k: spec[k] for k in BLOCK_KEYS if k in spec}
    if block["type"] == "four_dots":
        block.setdefault("side", Plate().side_m)
    lines = [f"format: {FORMAT_2}", f"setup: {setup}", "target:"]
    lines += [f"  {key}: {_flow(value)}" for key, value in block.items()]
    key = MOUNT_KEY[setup]
    return "\n".join(
        lines
        + [
            f"  # {key}: the mount, 4x4 in metres ({MOUNT_WORDS[key]});",
            "  # mount_known: false lets the calibration estimate it",
        ]
    )


def _flow(value) -> str:
    return yaml.safe_dump(value, default_flow_style=True).splitlines()[0]


def _mm(value_m: float) -> str:
    return f"{value_m * 1000:g} mm"


def _hsv(box) -> str:
    return f"H {box.h[0]:g}-{box.h[1]:g}°, S {box.s[0]:g}-{box.s[1]:g}, V {box.v[0]:g}-{box.v[1]:g}"


def describe(target: Target) -> str:
    """One line: what is printed, in the words and units of session.yaml."""
    if target.type == "four_dots":
        side_m = float(np.linalg.norm(target.points_m[0] - target.points_m[1]))
        return f"four-dot plate (thesis §2.1): dots 1..4 at the corners of a square of side a = {_mm(side_m)}"
    cols, rows = target.pattern
    if target.type == "chessboard":
        squares = f"{cols + 1} x {rows + 1} squares"
        return f"chessboard: {cols} x {rows} inner corners ({squares}), square {_mm(target.square_m)}"
    if target.type == "charuco":
        return (
            f"ChArUco: {cols} x {rows} inner corners ({cols + 1} x {rows + 1} squares), square "
            f"{_mm(target.square_m)}, marker {_mm(target.marker_m)}, {target.dictionary}"
            + (", legacy pattern" if target.legacy else "")
        )
    kind = "asymmetric circle grid" if target.type == "asymmetric_circles" else "circle grid"
    return f"{kind}: {cols} x {rows} circles, spacing {_mm(target.spacing_m)}"


def frame_words(target: Target) -> str:
    if target.type == "four_dots":
        return (
            "Plate frame: origin at the centre, x towards the red dot 1, y towards dot 2, z out of the printed "
            "face (towards the camera). The detector looks for green "
            f"{_hsv(Detection().green)} and red {_hsv(Detection().red)} (docs/detection.md): check the print "
            "with spotcal detect's testing figures under your light."
        )
    return (
        "Target frame: origin at point 0 (the arrows' corner), x towards point 1, y along the columns, "
        "z into the board (away from a camera that sees this face). Glue it flat on a rigid board."
    )
