"""The IRp-6 arm as a Pinocchio model: joint angles (radians) to effector_in_base."""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np
import pinocchio as pin

from .transforms import Transform

BUILTIN_URDFS = {"irp6p": "irp6p.urdf", "irp6ot": "irp6ot.urdf"}
EFFECTOR_FRAME = "effector"


def urdf_path(name_or_path: str, relative_to: Path | None = None) -> Path:
    """A built-in robot name (``irp6p``, ``irp6ot``) or a URDF path (relative to a session)."""
    if name_or_path in BUILTIN_URDFS:
        return Path(str(resources.files("spotcal.core") / "robots" / BUILTIN_URDFS[name_or_path]))
    path = Path(name_or_path)
    if not path.is_absolute() and relative_to is not None:
        path = relative_to / path
    return path


class Robot:
    """Forward kinematics of one URDF, with joint limits."""

    def __init__(self, urdf: Path, frame: str = EFFECTOR_FRAME):
        self.urdf = Path(urdf)
        self.model = pin.buildModelFromUrdf(str(self.urdf))
        self.data = self.model.createData()
        if not self.model.existFrame(frame):
            raise ValueError(f"{self.urdf}: no frame named '{frame}'")
        self.frame = frame
        self.frame_id = self.model.getFrameId(frame)

    @property
    def dof(self) -> int:
        return self.model.nq

    @property
    def revolute(self) -> np.ndarray:
        """(dof,) whether each joint turns (its q in radians) rather than slides (metres: irp6ot's track)."""
        return np.array([joint.shortname().startswith("JointModelR") for joint in self.model.joints[1:]])

    @property
    def lower_limits(self) -> np.ndarray:
        return np.array(self.model.lowerPositionLimit)

    @property
    def upper_limits(self) -> np.ndarray:
        return np.array(self.model.upperPositionLimit)

    def within_limits(self, q_rad) -> bool:
        q = np.asarray(q_rad, float)
        return bool(np.all(q >= self.lower_limits - 1e-9) and np.all(q <= self.upper_limits + 1e-9))

    def effector_in_base(self, q_rad) -> Transform:
        q = np.asarray(q_rad, dtype=float).reshape(-1)
        if q.size != self.dof:
            raise ValueError(f"{self.urdf.name}: expected {self.dof} joint angles, got {q.size}")
        pin.framesForwardKinematics(self.model, self.data, q)
        return Transform("effector", "base", pin.SE3(self.data.oMf[self.frame_id]))

    def effector_in_base_m(self, q_rad) -> np.ndarray:
        """(N, 4, 4) effector_in_base of each row of ``q_rad`` (N, dof): plain matrices, metres, for
        numeric kernels that evaluate many poses at every step."""
        out = np.empty((len(q_rad), 4, 4))
        for i, q in enumerate(np.asarray(q_rad, dtype=float)):
            pin.framesForwardKinematics(self.model, self.data, q)
            out[i] = self.data.oMf[self.frame_id].homogeneous
        return out

    def jacobian(self, q_rad) -> np.ndarray:
        """6 x dof Jacobian of the effector frame in its own (LOCAL) frame: a joint step dq moves the
        effector to ``effector_in_base(q) * exp6(J dq)`` (rows: linear, then angular)."""
        q = np.asarray(q_rad, dtype=float).reshape(-1)
        return pin.computeFrameJacobian(self.model, self.data, q, self.frame_id, pin.ReferenceFrame.LOCAL)


@lru_cache(maxsize=8)
def load_robot(urdf: str, frame: str = EFFECTOR_FRAME) -> Robot:
    """A cached `Robot` (models are immutable once built)."""
    return Robot(Path(urdf), frame)
