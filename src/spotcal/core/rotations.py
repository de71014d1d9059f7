"""Rotations as robot controllers and tools write them, each convention named so it cannot be misread.

Every convention maps its numbers to a rotation matrix R (a frame's axes in its parent, as in
``a_in_b``); scipy does the arithmetic. Upper-case axes in scipy's sequences are intrinsic (about
the turning frame's own axes), lower-case extrinsic (about the fixed parent axes), so
``"ZYX"`` with (a, b, c) and ``"xyz"`` with (c, b, a) are the same matrix Rz(a)·Ry(b)·Rx(c).

============  ===========================  ===========================================================
name          numbers                      meaning
============  ===========================  ===========================================================
rpy-deg       roll pitch yaw (deg)         about the fixed x, y, z axes: R = Rz(yaw)·Ry(pitch)·Rx(roll)
rpy-rad       roll pitch yaw (rad)         the same in radians (ROS, the jin2023 dataset)
zyx-deg       a b c (deg)                  intrinsic Z, Y', X'': R = Rz(a)·Ry(b)·Rx(c)
kuka-abc      A B C (deg)                  KUKA: A about Z, B about Y', C about X'' (= zyx-deg)
fanuc-wpr     W P R (deg)                  FANUC: W about fixed X, P about fixed Y, R about fixed Z (= rpy-deg)
rotvec        rx ry rz (rad)               rotation vector, angle = norm (Universal Robots)
quat-xyzw     qx qy qz qw                  unit quaternion, scalar last (ROS, scipy)
quat-wxyz     qw qx qy qz                  unit quaternion, scalar first (ABB q1..q4)
============  ===========================  ===========================================================
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

# name -> (column names, scipy kind, scipy argument)
CONVENTIONS = {
    "rpy-deg": (("roll_deg", "pitch_deg", "yaw_deg"), "euler", ("xyz", True)),
    "rpy-rad": (("roll_rad", "pitch_rad", "yaw_rad"), "euler", ("xyz", False)),
    "zyx-deg": (("a_deg", "b_deg", "c_deg"), "euler", ("ZYX", True)),
    "kuka-abc": (("a_deg", "b_deg", "c_deg"), "euler", ("ZYX", True)),
    "fanuc-wpr": (("w_deg", "p_deg", "r_deg"), "euler", ("xyz", True)),
    "rotvec": (("rx_rad", "ry_rad", "rz_rad"), "rotvec", None),
    "quat-xyzw": (("qx", "qy", "qz", "qw"), "quat", False),
    "quat-wxyz": (("qw", "qx", "qy", "qz"), "quat", True),
}
QUATERNION_TOLERANCE = 1e-3  # |q| further than this from 1 is a corrupt row, not rounding


def columns(convention: str) -> tuple[str, ...]:
    """The names of the numbers a convention writes, in its order."""
    return CONVENTIONS[_known(convention)][0]


def _known(convention: str) -> str:
    if convention not in CONVENTIONS:
        raise ValueError(f"unknown rotation convention {convention!r}; known: {', '.join(CONVENTIONS)}")
    return convention


def to_matrices(values, convention: str) -> np.ndarray:
    """(N, k) numbers in ``convention`` -> (N, 3, 3) rotation matrices. Quaternions must have unit
    norm (within `QUATERNION_TOLERANCE`): a wrong order or a missing component is refused, not
    silently normalised."""
    names, kind, argument = CONVENTIONS[_known(convention)]
    values = np.atleast_2d(np.asarray(values, float))
    if values.shape[1] != len(names):
        raise ValueError(f"{convention} needs {len(names)} numbers ({', '.join(names)}), got {values.shape[1]}")
    if kind == "euler":
        sequence, degrees = argument
        return Rotation.from_euler(sequence, values, degrees=degrees).as_matrix()
    if kind == "rotvec":
        return Rotation.from_rotvec(values).as_matrix()
    norm = np.linalg.norm(values, axis=1)
    bad = np.flatnonzero(np.abs(norm - 1) > QUATERNION_TOLERANCE)
    if bad.size:
        raise ValueError(f"quaternion {bad[0] + 1} ({', '.join(names)}) has norm {norm[bad[0]]:.6f}, not 1")
    return Rotation.from_quat(values / norm[:, None], scalar_first=argument).as_matrix()


def from_matrices(rotations, convention: str) -> np.ndarray:
    """(N, 3, 3) rotation matrices -> (N, k) numbers in ``convention`` (quaternions with w ≥ 0)."""
    names, kind, argument = CONVENTIONS[_known(convention)]
    rotation = Rotation.from_matrix(np.asarray(rotations, float).reshape(-1, 3, 3))
    if kind == "euler":
        sequence, degrees = argument
        return rotation.as_euler(sequence, degrees=degrees)
    if kind == "rotvec":
        return rotation.as_rotvec()
    return rotation.as_quat(canonical=True, scalar_first=argument)
