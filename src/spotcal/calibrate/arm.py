"""The arm's own error: small parameter blocks of the engine's residual model (`refine.Model`).

A real arm's Cartesian reading errs mostly systematically (the same at nearby poses: joint
offsets, link lengths, a bent flange), which no per-pose noise model learns. These models correct
every reading ``effector_in_base`` = (R, t) before the chain (`points.chain_of`) is formed, fitted
jointly with the sensor and the mount, and carried into every leave-one-pose-out prediction:

* ``plain``: none (today's model);
* ``joint_offsets``: where the readings are a URDF's kinematics of reported joint angles, an offset
  per joint the data can tell apart (`joints`): the physical model of such an arm, tried first;
* ``target_scale``: the target's points scaled by ``s`` (a print not at 100 %). Against a
  camera that measures no depth this is the same as scaling the arm's translations by ``1 / s``:
  a monocular camera sees only their ratio;
* ``affine``: positions ``t' = t + B (t − t̄)``, B 3×3 (m per m), t̄ the readings' mean (fixed:
  a shift of every reading is the sensor's or the mount's, so t̄ only centres B). B's isotropic
  part is the target's scale again, so the target is not scaled here;
* ``affine_rotation``: as ``affine``, and the orientations turned by a small rotation linear in
  position, ``R' = exp([C (t − t̄)]×) R``, C 3×3 (rad per m).

The parameters are absolute (``values``); `refine.Model` fits corrections ``x`` to them
(`ArmCorrection.moved`). Which model a session gets is decided by leave-one-pose-out
(`point_pipeline.choose_arm`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from . import joints
from .points import PointData

PLAIN = "plain"
SIZES = {PLAIN: 0, "target_scale": 1, "affine": 9, "affine_rotation": 18}  # the Cartesian models'
# simplest first: a richer model is taken only where it predicts better
ORDER = (PLAIN, joints.NAME, "target_scale", "affine", "affine_rotation")
WHAT = {
    PLAIN: "the readings as reported",
    joints.NAME: joints.WHAT,
    "target_scale": "the target's points scaled by s (a print not at 100 %, or the arm's lengths off by 1/s)",
    "affine": "effector positions t' = t + B (t - t_mean), B 3x3",
    "affine_rotation": "t' = t + B (t - t_mean), orientations turned by the rotation vector C (t - t_mean); B, C 3x3",
}


@dataclass(frozen=True)
class ArmCorrection:
    name: str
    values: np.ndarray  # (SIZES[name],) target_scale: s - 1; affine: B row-major; affine_rotation: B then C (rad/m)
    centre_m: np.ndarray  # (3,) t̄ the positions are taken about

    @classmethod
    def zero(cls, name: str, effector_in_base) -> "ArmCorrection":
        """No correction yet, about the readings' mean position."""
        return cls(name, np.zeros(SIZES[name]), np.asarray(effector_in_base, float)[:, :3, 3].mean(axis=0))

    @property
    def size(self) -> int:
        return SIZES[self.name]

    def moved(self, x) -> "ArmCorrection":
        return replace(self, values=self.values + np.asarray(x, float))

    @property
    def scale(self) -> float:
        return 1.0 + float(self.values[0]) if self.name == "target_scale" else 1.0

    @property
    def position_matrix(self) -> np.ndarray:
        """B (3, 3): zero where the model has none."""
        return self.values[:9].reshape(3, 3) if self.name.startswith("affine") else np.zeros((3, 3))

    @property
    def rotation_matrix(self) -> np.ndarray:
        """C (3, 3, rad per m): zero where the model has none."""
        return self.values[9:18].reshape(3, 3) if self.name == "affine_rotation" else np.zeros((3, 3))

    def readings(self, data: PointData) -> np.ndarray:
        """(N, 4, 4) ``data``'s readings corrected."""
        return self.effector_in_base(data.effector_in_base)

    def effector_in_base(self, readings) -> np.ndarray:
        """(N, 4, 4) the corrected readings."""
        out = np.array(readings, dtype=float)
        if not self.name.startswith("affine"):
            return out
        offset = out[:, :3, 3] - self.centre_m
        out[:, :3, 3] = out[:, :3, 3] + offset @ self.position_matrix.T
        if self.name == "affine_rotation":
            out[:, :3, :3] = Rotation.from_rotvec(offset @ self.rotation_matrix.T).as_matrix() @ out[:, :3, :3]
        return out

    def target_points(self, points_m) -> np.ndarray:
        return np.asarray(points_m, float) * self.scale

    def apply(self, data: PointData) -> PointData:
        """``data`` with its readings corrected and its target scaled."""
        return replace(
            data,
            effector_in_base=self.readings(data),
            target_points_m=self.target_points(data.target_points_m),
        )

    def sigmas(self, sigma) -> dict:
        """The 1σ of the parameters (``sigma``: (size,), ``values``' order), named as `parameters` names them."""
        sigma = np.asarray(sigma, float)
        out: dict = {}
        if self.name == "target_scale":
            out["target_scale"] = float(sigma[0])
        if self.name.startswith("affine"):
            out["B"] = sigma[:9].reshape(3, 3)
        if self.name == "affine_rotation":
            out["C_rad_per_m"] = sigma[9:18].reshape(3, 3)
        return out

    def parameters(self) -> dict:
        """calibration.json's parameters (rounded nowhere)."""
        out: dict = {"centre_m": self.centre_m}
        if self.name == "target_scale":
            out["target_scale"] = self.scale
        if self.name.startswith("affine"):
            out["B"] = self.position_matrix
        if self.name == "affine_rotation":
            out["C_rad_per_m"] = self.rotation_matrix
        return out


def start(name: str, data: PointData, estimate_mount: bool):
    """The model ``name`` (`ORDER`, not plain) at no correction: an `ArmCorrection`, or the
    `joints.JointOffsets` of ``data``'s robot (a ValueError where its readings are not joint angles)."""
    if name == joints.NAME:
        return joints.JointOffsets.zero(data, estimate_mount)
    return ArmCorrection.zero(name, data.effector_in_base)
