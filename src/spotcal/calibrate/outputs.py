"""The calibrate stage's contract files (docs/outputs.md): calibration.json, incremental.csv,
camera_in_base.ros.yaml and camera_in_base.txt."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..core.io import FLOAT_FORMAT, write_csv, write_json, write_text, write_yaml
from ..core.transforms import Transform
from .methods import centres_in_base
from .metrics import incremental_table
from .pipeline import Calibration, uncertainty_summary
from .validation import summary


def calibration_document(calibration: Calibration) -> dict:
    best = calibration.recommended
    return {
        "session": calibration.session,
        "camera_in_base": best.sensor.matrix,
        "plate_in_effector": best.mount.matrix,
        "plate_in_effector_estimated": calibration.estimate_plate,
        "method": best.name,
        "methods": {
            name: {
                "camera_in_base": e.sensor.matrix,
                "rms_reprojection_px": calibration.rms_px[name],
                "poses_used": e.poses_used,
            }
            for name, e in calibration.estimates.items()
        },
        "uncertainty": uncertainty_summary(calibration),
        "validation": summary(calibration.validation),
        "poses_rejected": calibration.rejected,
        "frames": "camera_in_base maps camera-frame points (m) to base-frame points: "
        "p_base = camera_in_base @ p_camera",
    }


def incremental_csv_table(calibration: Calibration) -> pd.DataFrame:
    """Method 3 per step (Table 1, Fig. 23) with its own δp against the localised centres."""
    data, plate = calibration.data, calibration.steps[0].mount
    return incremental_table(
        [s.sensor for s in calibration.steps], data.centre_in_camera_m, centres_in_base(data, plate)
    )


def ros_document(camera_in_base: Transform) -> dict:
    """ROS-style static transform (tf2 convention: the child frame's pose in the parent frame)."""
    x, y, z = camera_in_base.translation_m
    qx, qy, qz, qw = camera_in_base.quat_xyzw
    return {
        "header": {"frame_id": camera_in_base.parent},
        "child_frame_id": camera_in_base.child,
        "transform": {"translation": {"x": x, "y": y, "z": z}, "rotation": {"x": qx, "y": qy, "z": qz, "w": qw}},
    }


def matrix_text(camera_in_base: Transform) -> str:
    rows = [
        " ".join(format(v, FLOAT_FORMAT) for v in row)
        for row in np.where(camera_in_base.matrix == 0, 0.0, camera_in_base.matrix)
    ]
    return (
        f"# {camera_in_base.name}: p_{camera_in_base.parent} = M @ p_{camera_in_base.child}, metres\n"
        + "\n".join(rows)
        + "\n"
    )


def write_outputs(result: Calibration, calibration, incremental, ros, matrix) -> list[Path]:
    """The four contract files at the paths given (calibration.json, incremental.csv, the ROS YAML, the 4x4)."""
    best = result.recommended.sensor
    return [
        write_json(calibration, calibration_document(result)),
        write_csv(incremental, incremental_csv_table(result)),
        write_yaml(ros, ros_document(best)),
        write_text(matrix, matrix_text(best)),
    ]
