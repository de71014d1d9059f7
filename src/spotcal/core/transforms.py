"""Rigid transforms that carry their frame names, so an inversion mistake raises.

A `Transform` named ``child_in_parent`` maps coordinates of points expressed in
``child`` to coordinates in ``parent`` (metres): ``p_parent = T @ p_child``. It
is the pose of ``child`` in ``parent``. Composition checks the names:
``camera_in_base @ plate_in_camera`` gives ``plate_in_base``, while
``plate_in_camera @ camera_in_base`` raises `FrameMismatch`.

The arithmetic is Pinocchio's SE(3); quaternions are scalar-last (x, y, z, w)
as in scipy and ROS.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import FrameMismatch


def quat_to_matrix(quat_xyzw) -> np.ndarray:
    """The rotation matrix of a quaternion (x, y, z, w), normalised first: scipy's
    ``Rotation.from_quat(q).as_matrix()`` to the last bit (tests/core/test_transforms.py), without
    importing scipy.spatial, a quarter of a second in every job that only reads a session."""
    q = np.asarray(quat_xyzw, dtype=float)
    return _unit_quat_matrix(*(q / np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])))


def rotvec_to_matrix(rotvec_rad) -> np.ndarray:
    """The rotation matrix of a rotation vector (axis times angle, rad): scipy's
    ``Rotation.from_rotvec(v).as_matrix()`` to the last bit (tests/core/test_transforms.py) at a
    quarter of its cost, which a least-squares fit pays at every evaluation of its model."""
    rx, ry, rz = np.asarray(rotvec_rad, dtype=float).reshape(3).tolist()
    angle = math.sqrt(rx * rx + ry * ry + rz * rz)
    if angle <= 1e-3:  # scipy's Taylor series of sin(angle / 2) / angle
        angle2 = angle * angle
        scale = 0.5 - angle2 / 48 + angle2 * angle2 / 3840
    else:
        scale = math.sin(angle / 2) / angle
    return _unit_quat_matrix(rx * scale, ry * scale, rz * scale, math.cos(angle / 2))


def _unit_quat_matrix(x, y, z, w) -> np.ndarray:
    x2, y2, z2, w2 = x * x, y * y, z * z, w * w
    xy, zw, xz, yw, yz, xw = x * y, z * w, x * z, y * w, y * z, x * w
    return np.array(
        [
            [x2 - y2 - z2 + w2, 2 * (xy - zw), 2 * (xz + yw)],
            [2 * (xy + zw), -x2 + y2 - z2 + w2, 2 * (yz - xw)],
            [2 * (xz - yw), 2 * (yz + xw), -x2 - y2 + z2 + w2],
        ]
    )


def _rotation():
    """scipy's Rotation, imported where a conversion needs it (see `quat_to_matrix`)."""
    from scipy.spatial.transform import Rotation

    return Rotation


@dataclass(frozen=True)
class Transform:
    """The pose of frame ``child`` in frame ``parent``."""

    child: str
    parent: str
    se3: pin.SE3

    @classmethod
    def from_matrix(cls, matrix, child: str, parent: str) -> "Transform":
        m = np.asarray(matrix, dtype=float)
        if m.shape != (4, 4):
            raise ValueError(f"{child}_in_{parent}: expected a 4x4 matrix, got shape {m.shape}")
        if not np.allclose(m[3], [0, 0, 0, 1]):
            raise ValueError(f"{child}_in_{parent}: last row must be 0 0 0 1")
        rotation = m[:3, :3]
        if not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-6) or np.linalg.det(rotation) < 0:
            raise ValueError(f"{child}_in_{parent}: the 3x3 block is not a rotation")
        return cls(child, parent, pin.SE3(rotation, m[:3, 3].copy()))

    @classmethod
    def from_rotation_translation(cls, rotation, translation_m, child: str, parent: str) -> "Transform":
        return cls(child, parent, pin.SE3(np.asarray(rotation, float), np.asarray(translation_m, float).reshape(3)))

    @classmethod
    def from_xyz_quat(cls, xyz_m, quat_xyzw, child: str, parent: str) -> "Transform":
        """Build from a translation (metres) and a unit quaternion, scalar last."""
        return cls.from_rotation_translation(quat_to_matrix(quat_xyzw), xyz_m, child, parent)

    @classmethod
    def from_rvec_tvec(cls, rvec, tvec_m, child: str, parent: str) -> "Transform":
        """Build from OpenCV's Rodrigues vector and translation (as solvePnP returns)."""
        return cls.from_rotation_translation(rotvec_to_matrix(rvec), tvec_m, child, parent)

    @classmethod
    def identity(cls, child: str, parent: str) -> "Transform":
        return cls(child, parent, pin.SE3.Identity())

    @property
    def name(self) -> str:
        return f"{self.child}_in_{self.parent}"

    @property
    def matrix(self) -> np.ndarray:
        return np.array(self.se3.homogeneous)

    @property
    def rotation(self) -> np.ndarray:
        return np.array(self.se3.rotation)

    @property
    def translation_m(self) -> np.ndarray:
        return np.array(self.se3.translation)

    @property
    def quat_xyzw(self) -> np.ndarray:
        return _rotation().from_matrix(self.rotation).as_quat(canonical=True)

    @property
    def rvec(self) -> np.ndarray:
        return _rotation().from_matrix(self.rotation).as_rotvec()

    def inverse(self) -> "Transform":
        """The pose of ``parent`` in ``child``."""
        return Transform(self.parent, self.child, self.se3.inverse())

    def __matmul__(self, other: "Transform") -> "Transform":
        if not isinstance(other, Transform):
            return NotImplemented
        if self.child != other.parent:
            raise FrameMismatch(
                f"cannot compose {self.name} @ {other.name}: '{self.child}' must equal '{other.parent}'"
            )
        return Transform(other.child, self.parent, self.se3 * other.se3)

    def apply(self, points_in_child_m) -> np.ndarray:
        """Map points (N x 3, metres, in ``child``) into ``parent``."""
        p = np.atleast_2d(np.asarray(points_in_child_m, dtype=float))
        return p @ self.rotation.T + self.translation_m

    def euler_deg(self, seq: str = "ZYZ") -> np.ndarray:
        """Euler angles in degrees; ``ZYZ`` (intrinsic) as the thesis's robotics texts."""
        return _rotation().from_matrix(self.rotation).as_euler(seq, degrees=True)

    def distance_to(self, other: "Transform") -> tuple[float, float]:
        """Translation difference (metres) and rotation angle (degrees) between two same-named poses."""
        if (self.child, self.parent) != (other.child, other.parent):
            raise FrameMismatch(f"cannot compare {self.name} with {other.name}")
        delta = self.se3.inverse() * other.se3
        angle = np.degrees(np.linalg.norm(pin.log3(delta.rotation)))
        return float(np.linalg.norm(self.translation_m - other.translation_m)), float(angle)

    def to_dict(self) -> dict:
        return {"child": self.child, "parent": self.parent, "matrix": self.matrix.round(12).tolist()}
