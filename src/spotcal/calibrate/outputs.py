"""The calibrate stage's contract files (docs/outputs.md): calibration.json, and the sensor pose as ROS
YAML and as a 4x4 text (camera_pose.ros.yaml, camera_pose.txt: camera_in_base or camera_in_effector)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.io import FLOAT_FORMAT, write_json, write_text, write_yaml
from ..core.transforms import Transform
from .point_pipeline import PointCalibration, point_uncertainty
from .points import Estimate
from .validation import NOISE_FIXED, UNWEIGHTED, headline, summary


def frames_sentence(*transforms: Transform) -> str:
    """What each transform maps, for calibration.json's ``frames``."""
    return "; ".join(
        f"{t.name} maps {t.child}-frame points (m) to {t.parent}-frame points: p_{t.parent} = {t.name} @ p_{t.child}"
        for t in transforms
    )


def method_entry(estimate: Estimate, rms_px: float, **poses) -> dict:
    """One method's entry in calibration.json's ``methods``: its poses (``poses``: name -> 4x4), rms and poses used."""
    return {**poses, "rms_reprojection_px": rms_px, "poses_used": estimate.poses_used}


def point_calibration_document(calibration: PointCalibration, warnings=()) -> dict:
    """calibration.json of a general session: the sensor and the mount under their own names, and
    ``warnings`` (`plausibility`)."""
    best = calibration.recommended
    sensor, mount = best.sensor.name, best.mount.name
    document = {
        "session": calibration.session,
        "setup": calibration.data.setup,
        sensor: best.sensor.matrix,
        mount: best.mount.matrix,
        "target_mount_estimated": calibration.estimate_mount,
        "method": calibration.method,
        "method_choice": calibration.choice,
        "methods": {
            name: method_entry(
                e,
                calibration.rms_px[name],
                **{sensor: e.sensor.matrix, mount: e.mount.matrix},
                **({"validation": headline(calibration.held_out[name])} if name in calibration.held_out else {}),
                **(
                    {"validation_skipped": calibration.unvalidated[name]}
                    if name in (calibration.unvalidated or {})
                    else {}
                ),
            )
            for name, e in calibration.estimates.items()
        },
        "uncertainty": point_uncertainty(calibration),
        "validation": {
            **summary(calibration.validation, UNWEIGHTED if calibration.fit.weights is None else NOISE_FIXED),
            **({"coverage_68": calibration.coverage} if calibration.coverage is not None else {}),
        },
        "arm_model": calibration.arm,
        "poses_rejected": calibration.rejected,
        "warnings": list(warnings),
        "frames": frames_sentence(best.sensor, best.mount),
    }
    if calibration.depth_scale is not None:
        document["depth_scale"] = calibration.depth_scale
    if calibration.disc_radius_m is not None:
        document["dot_radius_m"] = calibration.disc_radius_m
    return document


def ros_document(pose: Transform) -> dict:
    """ROS-style static transform (tf2 convention: the child frame's pose in the parent frame)."""
    x, y, z = pose.translation_m
    qx, qy, qz, qw = pose.quat_xyzw
    return {
        "header": {"frame_id": pose.parent},
        "child_frame_id": pose.child,
        "transform": {"translation": {"x": x, "y": y, "z": z}, "rotation": {"x": qx, "y": qy, "z": qz, "w": qw}},
    }


def matrix_text(pose: Transform) -> str:
    rows = [" ".join(format(v, FLOAT_FORMAT) for v in row) for row in np.where(pose.matrix == 0, 0.0, pose.matrix)]
    return f"# {pose.name}: p_{pose.parent} = M @ p_{pose.child}, metres\n" + "\n".join(rows) + "\n"


def write_point_outputs(result: PointCalibration, calibration, ros, matrix, warnings=()) -> list[Path]:
    """calibration.json, the ROS YAML and the 4x4 text of the sensor pose, at the paths given."""
    document = point_calibration_document(result, warnings)
    return write_document(document, result.recommended.sensor, calibration, ros, matrix)


def write_document(document: dict, sensor: Transform, calibration, ros, matrix) -> list[Path]:
    """calibration.json ``document`` and its ``sensor`` pose as ROS YAML and 4x4 text, at the paths given."""
    return [
        write_json(calibration, document),
        write_yaml(ros, ros_document(sensor)),
        write_text(matrix, matrix_text(sensor)),
    ]
