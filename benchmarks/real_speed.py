"""benchmarks/real.py's speed table (issue 26): per real session and stage, the wall and CPU seconds
of spotcal's jobs as Snakemake's ``benchmark:`` files logged them in real.py's run
(logs/<session>/<rule>.benchmark.tsv), beside bare OpenCV/scipy baselines run here, in real.py's
process, right after that run:

* detect: the detector call alone on the session's frames (decoded before the clock), with the
  flags spotcal uses (benchmarks/detect_real.py's `opencv_baseline`, on ``threads`` threads);
  none for a session of observations another tool detected (jin2023);
* calibrate: what a user's own script does with the same detections and camera: each view's pose
  by solvePnP, Shah's closed form (calibrateRobotWorldHandEye) as the start, the plain
  12-parameter reprojection least squares (scipy, Levenberg–Marquardt with its own 2-point
  numerical Jacobian) and one such refit per left-out pose, started at the full fit;
* a session with images and no intrinsics (kuka2) also has calibrateCamera on the same corners,
  so that its whole baseline is detect + calibrateCamera + calibrate, against its fresh run: every
  job of the session (detect, intrinsics, its calibration job, report_session).

A session's calibration job (rule calibrate, or calibrate_plan where the session plans: kuka2's
Cartesian readings) also plans the next poses in the same Python since issue 26 (spotcal.jobs): its
row is the whole job, planning included, which the baseline does not do.

Ratios: the job's over the baseline's, wall and CPU (the machine's load hits the run and the
baselines at different moments: the CPU ratio is the steadier one). Goals (issue 26, on wall):
detect <= 1.3x, calibrate <= 1.0x, kuka2's fresh run <= 1.3x the whole baseline.
"""

from __future__ import annotations

import time
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

GOALS = {"detect": 1.3, "calibrate": 1.0, "fresh run": 1.3}
JOBS = ("detect", "intrinsics", "calibrate", "report_session")
CALIBRATION_RULES = ("calibrate", "calibrate_plan", "calibrate_thesis", "calibrate_thesis_plan")  # rules/calibrate.smk


def job_seconds(logs: Path, rule: str) -> tuple[float, float] | None:
    """(wall, CPU) seconds of a job from its benchmark file, None where it did not run."""
    path = logs / f"{rule}.benchmark.tsv"
    if not path.is_file():
        return None
    row = pd.read_csv(path, sep="\t").iloc[-1]
    return float(row["s"]), float(row["cpu_time"])


def timed(function) -> tuple[tuple[float, float], object]:
    wall, cpu = time.perf_counter(), time.process_time()
    out = function()
    return (time.perf_counter() - wall, time.process_time() - cpu), out


def _pose(x6) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = Rotation.from_rotvec(x6[:3]).as_matrix()
    out[:3, 3] = x6[3:]
    return out


def _x6(matrix) -> np.ndarray:
    return np.r_[Rotation.from_matrix(matrix[:3, :3]).as_rotvec(), matrix[:3, 3]]


def plain_calibration(chain, target_m, pixels, seen, camera_matrix, dist) -> list[np.ndarray]:
    """The user's script: ``chain`` (N, 4, 4) the robot transform from the mount's parent to the
    sensor's, ``pixels`` (N, M, 2) with ``seen`` (N, M); the 12 parameters of the full fit and of
    each leave-one-pose-out refit."""
    views = []
    for view, found in zip(pixels, seen):
        ok, rvec, tvec = cv2.solvePnP(target_m[found], view[found], camera_matrix, dist, flags=cv2.SOLVEPNP_IPPE)
        views.append(_pose(np.r_[rvec.ravel(), tvec.ravel()]))
    views = np.array(views)
    r_bw, t_bw, r_gc, t_gc = cv2.calibrateRobotWorldHandEye(
        [v[:3, :3] for v in views],
        [v[:3, 3:] for v in views],
        [c[:3, :3] for c in chain],
        [c[:3, 3:] for c in chain],
        method=cv2.CALIB_ROBOT_WORLD_HAND_EYE_SHAH,
    )
    world = np.eye(4)
    world[:3, :3], world[:3, 3] = r_bw, t_bw.ravel()
    gripper = np.eye(4)
    gripper[:3, :3], gripper[:3, 3] = r_gc, t_gc.ravel()
    start = np.r_[_x6(np.linalg.inv(gripper)), _x6(np.linalg.inv(world))]

    def residuals(x, keep):
        placed = np.linalg.inv(_pose(x[:6])) @ chain[keep] @ _pose(x[6:])
        in_camera = np.einsum("nij,kj->nki", placed[:, :3, :3], target_m) + placed[:, None, :3, 3]
        px, _ = cv2.projectPoints(in_camera.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), camera_matrix, dist)
        return (px.reshape(in_camera.shape[:2] + (2,)) - pixels[keep])[seen[keep]].ravel()

    every = np.arange(len(chain))
    full = least_squares(residuals, start, method="lm", args=(every,)).x
    return [full] + [least_squares(residuals, full, method="lm", args=(np.delete(every, i),)).x for i in every]


def calibrate_baseline(session, results: Path) -> tuple[float, float]:
    """(wall, CPU) of `plain_calibration` on the calibrate job's inputs (points.csv, camera.json),
    read before the clock starts."""
    from spotcal.calibrate.observations import first_effector_per_pose
    from spotcal.calibrate.points import chain_of
    from spotcal.intrinsics.outputs import read_camera_json

    effector = first_effector_per_pose(session)
    table = pd.read_csv(results / "points.csv")
    poses = np.sort(table["pose"].unique())
    target = np.asarray(session.target.points_m, float)
    pixels = np.full((len(poses), len(target), 2), np.nan)
    mean = table.groupby(["pose", "point"])[["u", "v"]].mean().reset_index()
    pixels[np.searchsorted(poses, mean["pose"]), mean["point"].to_numpy()] = mean[["u", "v"]].to_numpy()
    seen = np.isfinite(pixels).all(axis=-1)
    chain = chain_of(np.stack([effector[p] for p in poses]), session.setup)
    camera = read_camera_json(results / "camera.json")
    seconds, _ = timed(
        lambda: plain_calibration(chain, target, np.nan_to_num(pixels), seen, camera.matrix, camera.dist_coeffs)
    )
    return seconds


def intrinsics_baseline(session, results: Path) -> tuple[float, float]:
    """(wall, CPU) of calibrateCamera (default flags) on the detected corners of every frame."""
    table = pd.read_csv(results / "points.csv")
    target = np.asarray(session.target.points_m, np.float32)
    objects, images = [], []
    for _, frame in table.groupby("frame"):
        objects.append(target[frame["point"].to_numpy()])
        images.append(frame[["u", "v"]].to_numpy(np.float32))
    from spotcal.intrinsics.outputs import read_camera_json

    camera = read_camera_json(results / "camera.json")  # for the image size only
    size = (int(camera.width), int(camera.height))
    seconds, _ = timed(lambda: cv2.calibrateCamera(objects, images, size, None, None))
    return seconds


def speed_rows(raw: Path, results: Path, logs: Path, threads: int = 2) -> pd.DataFrame:
    """One row per session and stage: the job's and the baseline's wall and CPU seconds, the ratios."""
    from detect_real import opencv_baseline

    from spotcal.session.load import load_session

    rows = []
    for folder in sorted(p for p in raw.iterdir() if (p / "session.yaml").is_file()):
        session, out, log = load_session(folder), results / folder.name, logs / folder.name
        has_images = bool(session.frames["file"].fillna("").astype(str).str.len().gt(0).all())
        baselines = {"calibrate": calibrate_baseline(session, out)}
        if has_images:
            baselines["detect"], _ = timed(opencv_baseline(session, threads))
            if (out / "camera.json").is_file() and session.camera is None:
                baselines["intrinsics"] = intrinsics_baseline(session, out)
        jobs = {rule: job_seconds(log, rule) for rule in JOBS}
        jobs["calibrate"] = next(filter(None, (job_seconds(log, rule) for rule in CALIBRATION_RULES)), None)
        for stage in ("detect", "intrinsics", "calibrate"):
            rows.append(_row(folder.name, stage, jobs[stage], baselines.get(stage)))
        if has_images and session.camera is None:
            fresh = [sum(v[k] for v in jobs.values() if v is not None) for k in (0, 1)]
            whole = [sum(b[k] for b in baselines.values()) for k in (0, 1)]
            rows.append(_row(folder.name, "fresh run", fresh, whole))
    return pd.DataFrame(rows)


def _row(session: str, stage: str, job, baseline) -> dict:
    job = job or (np.nan, np.nan)
    baseline = baseline or (np.nan, np.nan)
    goal = GOALS.get(stage)
    ratio = job[0] / baseline[0]
    return {
        "session": session,
        "stage": stage,
        "job wall s": job[0],
        "job CPU s": job[1],
        "baseline wall s": baseline[0],
        "baseline CPU s": baseline[1],
        "wall ratio": ratio,
        "CPU ratio": job[1] / baseline[1],
        "goal": "" if goal is None or np.isnan(ratio) else f"<= {goal}",
        "met": "" if goal is None or np.isnan(ratio) else ("yes" if ratio <= goal else "NO"),
    }
