"""The arm's correction as robot software applies it (export/arm_correction.yaml, docs/outputs.md).

The calibration's arm model (calibration.json ``arm_model``, docs/calibration.md "The arm's own
error") corrects each reading ``effector_in_base`` = (R, t), metres, in the robot's base frame:

    t' = t + B (t - centre_m)                  B 3x3, m per m
    R' = exp([C (t - centre_m)]x) R            C 3x3, rad per m (the rotation vector is in the base frame)

The corrected answer holds for corrected readings only; the plain answer (export's other files)
for the readings as the arm reports them. `corrected_readings` is the one implementation: the
calibration's model (`spotcal.calibrate.arm.ArmCorrection`) corrects its readings with it too.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .answer import SENSOR_KEYS, sensor_key

NO_FORMULA = "none: readings are used as the arm reports them"
JOINT_OFFSETS = "joint_offsets"  # `spotcal.calibrate.joints`: corrects the joint angles, not the pose
JOINT_FORMULA = (
    "q' = q - offsets_deg for each joint in joints (degrees; the others unchanged), q the joint angles as the "
    "controller reports them; the corrected reading is the URDF's forward kinematics of q'"
)
FORMULA = (
    "t' = t + B (t - centre_m); R' = exp([C_rad_per_m (t - centre_m)]x) R; (R, t) = effector_in_base "
    "as the arm reports it (t in metres, base frame), (R', t') the corrected reading"
)


def corrected_readings(effector_in_base, centre_m, position_matrix, rotation_matrix) -> np.ndarray:
    """(N, 4, 4) readings ``effector_in_base`` (N, 4, 4, metres) corrected by B = ``position_matrix``
    (3, 3, m per m) and C = ``rotation_matrix`` (3, 3, rad per m) about ``centre_m`` (3,)."""
    out = np.array(effector_in_base, dtype=float)
    offset = out[:, :3, 3] - np.asarray(centre_m, float)
    out[:, :3, 3] = out[:, :3, 3] + offset @ np.asarray(position_matrix, float).T
    turn = offset @ np.asarray(rotation_matrix, float).T
    if np.any(turn):
        out[:, :3, :3] = Rotation.from_rotvec(turn).as_matrix() @ out[:, :3, :3]
    return out


def correct_reading(correction: dict, effector_in_base) -> np.ndarray:
    """One reading ``effector_in_base`` (4x4, metres, base frame) corrected as arm_correction.yaml
    (``correction``, as read) says; unchanged where its model moves no reading (plain, target_scale)."""
    if correction.get("model") == JOINT_OFFSETS:
        raise ValueError(
            "this correction is of the joint angles (joint_offsets): subtract offsets_deg from the joints it names "
            "and take the URDF's forward kinematics; a Cartesian reading cannot be corrected with it"
        )
    zero = np.zeros((3, 3))
    return corrected_readings(
        np.asarray(effector_in_base, float)[None],
        correction.get("centre_m", np.zeros(3)),
        correction.get("B", zero),
        correction.get("C_rad_per_m", zero),
    )[0]


PARAMETERS = ("joints", "offsets_deg", "not_fitted")  # a joint_offsets model's
MOUNT_KEYS = ("target_in_effector", "target_in_base", "plate_in_effector")


def plain_calibration(calibration: dict) -> dict:
    """calibration.json with the plain answer (``arm_model.plain``: for the readings as the arm
    reports them) in place of the recommended one and its own 1σ; as it is where the chosen model
    is plain (then the two are one) or none was fitted."""
    arm = calibration.get("arm_model") or {}
    plain = arm.get("plain")
    if not plain or arm.get("name") == "plain":
        return calibration
    key = sensor_key(calibration)
    return {**calibration, key: plain[key], "uncertainty": plain["uncertainty"]}


def correction_document(calibration: dict) -> dict:
    """arm_correction.yaml: the arm model calibration.json chose, its parameters and their 1σ, how to
    apply it to a reading, the corrected and the plain answer, and what it does and gains."""
    arm = calibration.get("arm_model") or {"name": "plain", "parameters": {}}
    key = sensor_key(calibration)
    mount = next((k for k in MOUNT_KEYS if k in calibration), None)
    joints = arm["name"] == JOINT_OFFSETS
    moves = arm["name"].startswith("affine") or joints
    document = {
        "session": calibration.get("session"),
        "model": arm["name"],
        "what": arm.get("what", "the readings as reported"),
        "readings": "effector_in_base as the arm reports it: the effector's pose in the robot's base frame, "
        "translation in metres",
        "formula": (JOINT_FORMULA if joints else FORMULA) if moves else NO_FORMULA,
        **{k: v for k, v in arm["parameters"].items() if k in ("centre_m", "B", "C_rad_per_m", *PARAMETERS)},
        "sigma_1": {k: v for k, v in (arm.get("sigma") or {}).items() if k in ("B", "C_rad_per_m", "offsets_deg")},
        "corrected_answer": {
            "what": f"{key} ({SENSOR_KEYS[key]} frame, metres) for readings corrected by this model"
            + ("" if moves else ": it corrects none, so this is the answer for the readings as reported"),
            key: calibration[key],
            **({mount: calibration[mount]} if mount else {}),
        },
        "plain_answer": {
            "what": f"{key} for the readings as reported: what the other export files hold",
            key: plain_calibration(calibration)[key],
        },
    }
    if "largest_shift_mm" in arm:
        document["largest_shift_mm"] = arm["largest_shift_mm"]
        document["largest_turn_deg"] = arm["largest_turn_deg"]
    if "loo_with" in arm:
        document["held_out_px"] = {
            "corrected": {k: arm["loo_with"][k] for k in ("loo_px_median", "loo_px_p95")},
            "as_reported": {k: arm["loo_without"][k] for k in ("loo_px_median", "loo_px_p95")},
        }
    if arm.get("meaning"):
        document["meaning"] = arm["meaning"]
    return document
