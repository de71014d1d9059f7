"""Where truth exists (simulated sessions): the true error of every method and the ideal bound.

Only this module reads the truth; the calibration itself never does.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..session import Session
from ..transforms import Transform
from ..truth import Truth
from .ideal import ideal_bound, measured_noise
from .observations import DOT_PX, first_effector_per_pose, read_frames
from .refine import local_error
from .weighting import NoiseModel


def true_errors(camera_in_base: Transform, truth: Truth) -> dict:
    """Error of an estimate: norm (mm, deg) and components (local parameters, base axes)."""
    dt, da = camera_in_base.distance_to(truth.camera_in_base)
    x = local_error(camera_in_base, truth.camera_in_base)
    return {"translation_error_mm": dt * 1e3, "rotation_error_deg": da,
            "translation_mm": x[3:] * 1e3, "rotation_deg": np.degrees(x[:3])}


def session_noise(session: Session, truth: Truth, frames: pd.DataFrame, poses) -> NoiseModel:
    """Detection and robot noise of the session, measured against the truth on the given poses."""
    true_dots = truth.dots.set_index("frame").loc[frames["frame"], DOT_PX].to_numpy(float)
    reported = first_effector_per_pose(session)
    return measured_noise(frames[DOT_PX].to_numpy(float), true_dots, frames["pose"].to_numpy(),
                          [reported[p] for p in poses], [truth.poses[p].effector_in_base.matrix for p in poses])


def accuracy_document(session: Session, truth: Truth, calibration: dict, frames_csv, trials: int = 200) -> dict:
    """accuracy.json: true errors per method, the ideal-estimator bound, and the recommended's ratio to it."""
    frames = read_frames(frames_csv)
    best = calibration["method"]
    poses = sorted(calibration["methods"][best]["poses_used"])
    frames = frames[frames["pose"].isin(poses)]
    noise = session_noise(session, truth, frames, poses)
    counts = frames.groupby("pose").size().reindex(poses).to_numpy()
    bound = ideal_bound(truth.camera_in_base, [truth.poses[p].effector_in_base.matrix for p in poses],
                        truth.plate_in_effector, session.camera, session.plate.dots_in_plate_m, counts, noise,
                        not session.plate.in_effector_known, trials=trials)
    errors = {name: true_errors(Transform.from_matrix(m["camera_in_base"], "camera", "base"), truth)
              for name, m in sorted(calibration["methods"].items())}
    sigma = calibration["uncertainty"]
    recommended = errors[best]
    return {
        "session": session.name,
        "method": best,
        "methods": errors,
        "ideal": {**bound.to_dict(), "noise": noise.to_dict()},
        "recommended_over_ideal": {"translation": recommended["translation_error_mm"] / bound.translation_rms_mm,
                                   "rotation": recommended["rotation_error_deg"] / bound.rotation_rms_deg},
        "recommended_error_in_sigma": {
            "translation": np.abs(recommended["translation_mm"]) / np.asarray(sigma["translation_mm"]),
            "rotation": np.abs(recommended["rotation_deg"]) / np.asarray(sigma["rotation_deg"])},
    }


def accuracy_table(document: dict) -> pd.DataFrame:
    """One row per method plus the ideal estimator's RMS: true error of camera_in_base."""
    rows = [{"estimator": name, "translation_error_mm": e["translation_error_mm"], "rotation_error_deg": e["rotation_error_deg"]}
            for name, e in document["methods"].items()]
    ideal = document["ideal"]
    rows.append({"estimator": "ideal (ML Monte-Carlo RMS)", "translation_error_mm": ideal["translation_rms_mm"],
                 "rotation_error_deg": ideal["rotation_rms_deg"]})
    return pd.DataFrame(rows)
