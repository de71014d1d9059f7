"""Where truth exists (simulated sessions): the true error of every method and two ideal bounds.

Only this module reads the truth; the calibration itself never does.

Two bounds, the same Monte-Carlo (same trials, same draws) with two per-pose floors:
``ideal`` is bias-free by definition (floor 0): what an estimator reaches whose only errors are
frame noise and the arm's readings; the issue's accuracy goal is stated against it.
``ideal_with_detector_bias`` adds the floor the session's detector actually has, the per-pose
bias of the dots the calibration fitted (docs/calibration.md, "Estimator against its bound"):
no estimator can average that away, so the ratio to it says how close the fit is to what these
detections allow, while the ratio to the first says how far detection is from ideal too.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from ..core.transforms import Transform
from ..session.model import Session
from ..session.truth import TargetTruth, Truth
from .ideal import Bound, ideal_bound, measured_detection_noise, measured_noise
from .observations import DOT_PX, first_effector_per_pose, pose_data, read_frames
from .refine import centred_on_discs, local_error
from .weighting import NoiseModel

BOUNDS = {"ideal": "ideal, bias-free", "ideal_with_detector_bias": "ideal with the detector's per-pose bias"}


def true_errors(camera_in_base: Transform, truth: Truth) -> dict:
    """Error of an estimate: norm (mm, deg) and components (local parameters, base axes)."""
    return pose_errors(camera_in_base, truth.camera_in_base)


def pose_errors(estimate: Transform, true: Transform) -> dict:
    """Error of a pose against the true one: norm (mm, deg) and components (local parameters, the
    parent frame's axes)."""
    dt, da = estimate.distance_to(true)
    x = local_error(estimate, true)
    return {
        "translation_error_mm": dt * 1e3,
        "rotation_error_deg": da,
        "translation_mm": x[3:] * 1e3,
        "rotation_deg": np.degrees(x[:3]),
    }


def session_noise(session: Session, truth: Truth, frames: pd.DataFrame, poses) -> NoiseModel:
    """Detection and robot noise of the session, measured against the truth on the given poses."""
    true_dots = truth.dots.set_index("frame").loc[frames["frame"], DOT_PX].to_numpy(float)
    reported = first_effector_per_pose(session)
    return measured_noise(
        frames[DOT_PX].to_numpy(float),
        true_dots,
        frames["pose"].to_numpy(),
        [reported[p] for p in poses],
        [truth.poses[p].effector_in_base.matrix for p in poses],
    )


def centring_offsets_px(session: Session, calibration: dict, frames_csv, frames: pd.DataFrame) -> pd.DataFrame:
    """Per pose (index), the calibration's centroid-to-centre move of each dot (DOT_PX columns, px):
    the engine's move (`refine.centred_on_discs`) with the dot radius it used, at its answer's poses
    (the move depends on the pose only through the geometry: the start's or the answer's differ far
    below the detection noise)."""
    data, _, _ = pose_data(session, frames_csv, frames=frames)
    sensor = Transform.from_matrix(calibration["camera_in_base"], "camera", "base")
    mount = Transform.from_matrix(calibration["plate_in_effector"], "plate", "effector")
    points = data.points(session.plate.dots_in_plate_m)
    moved, _ = centred_on_discs(points, session.camera, sensor, mount, calibration.get("dot_radius_m"))
    return pd.DataFrame((data.dots_px - moved.pixels_px).reshape(len(data), -1), index=data.poses, columns=DOT_PX)


def detector_bias_px(frames: pd.DataFrame, offsets_px: pd.DataFrame, truth_dots: pd.DataFrame) -> float:
    """The per-pose detection bias of the dots the calibration fits, px per coordinate: frames
    (frames.csv ``ok`` rows) moved by their pose's ``offsets_px``, against truth_dots.csv, less
    the part the frame scatter explains (`ideal.measured_detection_noise`)."""
    moved = frames.assign(status="ok")
    moved[DOT_PX] = frames[DOT_PX].to_numpy(float) - offsets_px.loc[frames["pose"], DOT_PX].to_numpy(float)
    return measured_detection_noise(moved, truth_dots)[1]


def session_bounds(
    session: Session, truth: Truth, calibration: dict, frames_csv, poses, trials: int, seed: int = 0
) -> dict:
    """`BOUNDS` name -> (noise, Bound) on the given poses; one seed, so both share their draws."""
    detected = read_frames(frames_csv, sizes=True)
    frames = detected[detected["pose"].isin(poses)]
    noise = session_noise(session, truth, frames, poses)
    offsets = centring_offsets_px(session, calibration, frames_csv, detected)
    biased = replace(noise, floor_px=detector_bias_px(frames, offsets, truth.dots))
    counts = frames.groupby("pose").size().reindex(poses).to_numpy()
    effectors = [truth.poses[p].effector_in_base.matrix for p in poses]
    return {
        name: (
            n,
            ideal_bound(
                truth.camera_in_base,
                effectors,
                truth.plate_in_effector,
                session.camera,
                session.plate.dots_in_plate_m,
                counts,
                n,
                not session.plate.in_effector_known,
                trials=trials,
                seed=seed,
            ),
        )
        for name, n in zip(BOUNDS, (noise, biased))
    }


def ratio_to(errors: dict, bound: Bound) -> dict:
    """An estimate's true error over a bound's RMS (translation, rotation)."""
    return {
        "translation": errors["translation_error_mm"] / bound.translation_rms_mm,
        "rotation": errors["rotation_error_deg"] / bound.rotation_rms_deg,
    }


def accuracy_document(session: Session, truth: Truth, calibration: dict, frames_csv, trials: int = 200) -> dict:
    """accuracy.json: true errors per method and the recommended's error in its 1σ; where the truth
    has the dots and the arm's true poses too (`has_bound_truth`), both ideal bounds and the
    recommended's ratio to each."""
    best = calibration["method"]
    used = sorted(calibration["methods"][best]["poses_used"])
    errors = {
        name: true_errors(Transform.from_matrix(m["camera_in_base"], "camera", "base"), truth)
        for name, m in sorted(calibration["methods"].items())
    }
    sigma = calibration["uncertainty"]
    recommended = errors[best]
    document = {"session": session.name, "method": best, "methods": errors}
    bounds = (
        session_bounds(session, truth, calibration, frames_csv, used, trials) if has_bound_truth(truth, used) else {}
    )
    for name, (noise, bound) in bounds.items():
        document[name] = {**bound.to_dict(), "noise": noise.to_dict()}
        document[f"recommended_over_{name}"] = ratio_to(recommended, bound)
    document["recommended_error_in_sigma"] = {
        "translation": np.abs(recommended["translation_mm"]) / np.asarray(sigma["translation_mm"]),
        "rotation": np.abs(recommended["rotation_deg"]) / np.asarray(sigma["rotation_deg"]),
    }
    return document


def point_accuracy_document(calibration: dict, truth: TargetTruth) -> dict:
    """accuracy.json of a session of any target: the true error of every method's sensor
    (camera_in_base or camera_in_effector) and target mount, and the recommended's in its 1σ."""
    sensor, mount = truth.rig, truth.mount
    errors = {}
    for name, method in sorted(calibration["methods"].items()):
        errors[name] = {
            "sensor": pose_errors(Transform.from_matrix(method[sensor.name], sensor.child, sensor.parent), sensor),
            "mount": pose_errors(Transform.from_matrix(method[mount.name], mount.child, mount.parent), mount),
        }
    best, sigma = calibration["method"], calibration["uncertainty"]
    recommended = errors[best]["sensor"]
    return {
        "session": calibration["session"],
        "setup": truth.setup,
        "sensor": sensor.name,
        "mount": mount.name,
        "method": best,
        "methods": errors,
        "recommended_error_in_sigma": {
            "translation": np.abs(recommended["translation_mm"]) / np.asarray(sigma["translation_mm"]),
            "rotation": np.abs(recommended["rotation_deg"]) / np.asarray(sigma["rotation_deg"]),
        },
    }


def has_bound_truth(truth: Truth, poses) -> bool:
    """Whether the ideal bounds can be computed: they need the true dots (truth_dots.csv), the true
    plate_in_effector and the true arm pose of every pose used, which a measured truth.yaml lacks."""
    known = [truth.poses.get(p) for p in poses]
    has_poses = all(t is not None and t.effector_in_base is not None for t in known)
    return truth.dots is not None and truth.plate_in_effector is not None and has_poses


def accuracy_table(document: dict) -> pd.DataFrame:
    """One row per method plus each ideal bound's RMS (those the document has): true error of the
    camera's pose (camera_in_base, or camera_in_effector of a session of any target: ``sensor``)."""
    rows = [
        {
            "estimator": name,
            "translation_error_mm": e.get("sensor", e)["translation_error_mm"],
            "rotation_error_deg": e.get("sensor", e)["rotation_error_deg"],
        }
        for name, e in document["methods"].items()
    ]
    for name, label in BOUNDS.items():
        if name in document:
            rows.append(
                {
                    "estimator": f"{label} (ML Monte-Carlo RMS)",
                    "translation_error_mm": document[name]["translation_rms_mm"],
                    "rotation_error_deg": document[name]["rotation_rms_deg"],
                }
            )
    return pd.DataFrame(rows)
