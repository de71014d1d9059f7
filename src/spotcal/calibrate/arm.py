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

from ..export.correction import corrected_readings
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

    @classmethod
    def from_parameters(cls, name: str, parameters: dict) -> "ArmCorrection":
        """The correction calibration.json's ``arm_model`` (``name``, ``parameters``) states."""
        position = np.ravel(parameters.get("B", np.zeros((3, 3))))
        turn = np.ravel(parameters.get("C_rad_per_m", np.zeros((3, 3))))
        values = {
            PLAIN: [],
            "target_scale": [parameters.get("target_scale", 1.0) - 1.0],
            "affine": position,
            "affine_rotation": np.concatenate([position, turn]),
        }[name]
        return cls(name, np.asarray(values, float), np.asarray(parameters.get("centre_m", np.zeros(3)), float))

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
        """(N, 4, 4) the corrected readings (`spotcal.export.correction`, as robot software corrects them)."""
        return corrected_readings(readings, self.centre_m, self.position_matrix, self.rotation_matrix)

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


def pose_changes(poses, readings, corrected) -> list[dict]:
    """Per pose (``poses`` ids): what a correction does to its reading (``readings`` effector_in_base
    (N, 4, 4) as reported, ``corrected`` as the model corrects them), in the base frame: the shift
    in mm (x, y, z and its length) and the turn in degrees."""
    readings, corrected = np.asarray(readings, float), np.asarray(corrected, float)
    shift_m = corrected[:, :3, 3] - readings[:, :3, 3]
    turn_rad = Rotation.from_matrix(corrected[:, :3, :3] @ np.transpose(readings[:, :3, :3], (0, 2, 1))).as_rotvec()
    return [
        {
            "pose": int(pose),
            **{f"d{axis}_mm": float(v) * 1e3 for axis, v in zip("xyz", shift)},
            "shift_mm": float(np.linalg.norm(shift)) * 1e3,
            "turn_deg": float(np.degrees(np.linalg.norm(turn))),
        }
        for pose, shift, turn in zip(poses, shift_m, turn_rad)
    ]


def meaning(name: str, changes: list[dict], loo_with: dict, loo_without: dict, scale: float = 1.0) -> str:
    """What the chosen model means for the user, in one sentence (the report's answer box)."""
    predicted = (
        f"a held-out pose is predicted to {loo_with['loo_px_median']:.2f} px median, {loo_with['loo_px_p95']:.2f} px "
        f"in 95 % (p95), against {loo_without['loo_px_median']:.2f} / {loo_without['loo_px_p95']:.2f} px with the "
        "readings as reported"
    )
    if name == PLAIN:
        return (
            "No model of the arm's own error predicted the held-out poses better than the readings as the arm "
            f"reports them, so they are used as they are: a held-out pose is predicted to "
            f"{loo_with['loo_px_median']:.2f} px median, {loo_with['loo_px_p95']:.2f} px in 95 % (p95)."
        )
    if name == "target_scale":
        return (
            f"The target measures {scale:.4f} times its stated size against the arm's translations (a print not at "
            f"100 %, or the arm's lengths off by as much); with that scale {predicted}."
        )
    shift = [c["shift_mm"] for c in changes]
    turn = max((c["turn_deg"] for c in changes), default=0.0)
    turned = f" and turned by up to {turn:.2g}°" if name in ("affine_rotation", joints.NAME) else ""
    how = (
        "each reading's joint angles corrected (export/arm_correction.yaml: subtract its offsets_deg)"
        if name == joints.NAME
        else "each reading corrected (export/arm_correction.yaml, spotcal correct-pose)"
    )
    return (
        f"Your arm's positions are off by up to {max(shift):.2g} mm (median {np.median(shift):.2g} mm){turned} across "
        f"these {len(changes)} poses, in a pattern the {name} model learns from them: with {how} {predicted}."
    )


def start(name: str, data: PointData, estimate_mount: bool):
    """The model ``name`` (`ORDER`, not plain) at no correction: an `ArmCorrection`, or the
    `joints.JointOffsets` of ``data``'s robot (a ValueError where its readings are not joint angles)."""
    if name == joints.NAME:
        return joints.JointOffsets.zero(data, estimate_mount)
    return ArmCorrection.zero(name, data.effector_in_base)
