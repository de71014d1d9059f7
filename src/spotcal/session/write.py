"""Writing a session folder: session.yaml and poses.csv from a loaded `Session`."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.io import write_csv, write_yaml
from .model import FORMAT, POSE_COLUMNS, Session, joint_columns


def session_document(session: Session) -> dict:
    """The session.yaml mapping that `load_session` reads back as ``session``'s settings."""
    cam, plate, det, cap = session.camera, session.plate, session.detection, session.capture
    doc = {
        "format": FORMAT,
        "kind": session.kind,
        "camera": {**vars(cam), "dist": list(cam.dist)},
        "plate": {
            "side": plate.side_m,
            "in_effector": plate.in_effector.matrix.tolist(),
            "in_effector_known": plate.in_effector_known,
        },
        "detection": {
            **{c: {k: list(getattr(getattr(det, c), k)) for k in "hsv"} for c in ("green", "red")},
            **{k: getattr(det, k) for k in ("min_size", "max_size", "max_count")},
        },
        "capture": vars(cap).copy(),
    }
    if session.robot is not None:
        doc["robot"] = vars(session.robot).copy()
    if session.calibration is not None:
        doc["calibration"] = session.calibration
    return doc


def write_session(folder, session: Session) -> Path:
    """Write ``session`` as session.yaml + poses.csv in ``folder`` (images are the caller's)."""
    folder = Path(folder)
    write_yaml(folder / "session.yaml", session_document(session))
    table = session.frames.copy()
    if session.effector_in_base is not None and not joint_columns(table.columns):
        poses = np.array([np.r_[t.translation_m, t.quat_xyzw] for t in session.effector_in_base])
        for j, col in enumerate(POSE_COLUMNS):
            table[col] = poses[:, j]
    write_csv(folder / "poses.csv", table)
    return folder
