"""A plate turned over in the gripper (thesis §2.1.2 footnote 6, §4.2), found with the robot's help.

The four dots alone cannot show it. Turned over about its x axis (the red dot's diagonal) the
plate puts its greens exactly where dots 4 and 2 were, so the image, the numbering and every
dot's position are those of the plate as mounted: nothing to find and nothing downstream to
spoil. Turned over about its y axis (or turned 180° in its plane, which looks the same) the red
dot sits where the arm pose puts dot 3. The robot settles that: with the right numbering
camera_in_base = plate_in_base · plate_in_camera⁻¹ is one rotation at every pose, while a pose
whose plate sits the other way round agrees with the others only when its dots are renumbered
from the opposite corner. Poses that agree under neither reading (a poor IPPE pose) are left
alone; so are sessions without arm poses and sessions where the plate never turns from pose to
pose (the two readings then differ by the same rotation everywhere and cannot be told apart).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pinocchio as pin

from ..core.camera import undistort_px
from ..session.model import Session
from .geometry import fit_square

TOLERANCE_DEG = 15.0  # IPPE rotation of a 7 cm plate at ~1 m is good to a few degrees
MIN_POSES = 3  # a majority needs at least three voices
RED_OPPOSITE = [2, 3, 0, 1]  # dots 1..4 of a plate turned over about y, in the image's numbering


def _camera_rotations(session: Session, frames: pd.DataFrame, dot_columns: list[str]) -> dict:
    """pose -> (rotation as numbered, rotation renumbered) of camera_in_base (3x3), from the pose's mean dots."""
    ok = frames[frames["status"] == "ok"]
    first_row = {pose: i for i, pose in reversed(list(enumerate(session.frames["pose"])))}
    out = {}
    for pose, group in ok.groupby("pose"):
        dots = group[dot_columns].to_numpy(float).reshape(-1, 4, 2).mean(axis=0)
        plate_in_base = (session.effector_in_base[first_row[pose]] @ session.plate.in_effector).rotation
        readings = []
        for order in (slice(None), RED_OPPOSITE):
            plate_in_camera = fit_square(undistort_px(session.camera, dots[order]), session.camera, session.plate)
            readings.append(plate_in_base @ plate_in_camera.plate_in_camera[:3, :3].T)
        out[int(pose)] = readings
    return out


def _apart_deg(a: np.ndarray, b: np.ndarray) -> float:
    """The angle between two rotations (Pinocchio's log, as `Transform.distance_to`)."""
    return float(np.degrees(np.linalg.norm(pin.log3(a.T @ b))))


def upside_down_poses(session: Session, frames: pd.DataFrame, dot_columns: list[str]) -> dict[int, str]:
    """pose -> explanation, for the poses whose plate was upside down."""
    if session.effector_in_base is None:
        return {}
    readings = _camera_rotations(session, frames, dot_columns)
    if len(readings) < MIN_POSES:
        return {}

    def votes(reference: np.ndarray) -> tuple[int, int]:
        near = [[_apart_deg(reference, r) < TOLERANCE_DEG for r in pair] for pair in readings.values()]
        return sum(a or b for a, b in near), sum(a for a, _ in near)  # ties go to the image's numbering

    reference = max((r for pair in readings.values() for r in pair), key=votes)
    flipped = {}
    for pose, (as_numbered, renumbered) in readings.items():
        off, back = _apart_deg(reference, as_numbered), _apart_deg(reference, renumbered)
        if off >= TOLERANCE_DEG and back < TOLERANCE_DEG:
            flipped[pose] = (
                f"plate upside down: the red dot is where the arm pose puts dot 3 (the camera of "
                f"the other poses is {back:.0f} deg away when renumbered, {off:.0f} deg as seen)"
            )
    return flipped
