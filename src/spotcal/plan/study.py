"""The simulated study: planner-chosen poses against random reachable poses and a thesis-like
hand-chosen spread; TRUE error of camera_in_base against the number of poses, over many seeds.

It works at the level of dot pixels, not images, to stay cheap: the true dots of each pose are
projected (`spotcal.calibrate.ideal.synthetic_pose_data`, cv2.projectPoints through the lens
model), detection noise is added per pose (frame noise averaged over the pose's frames plus a
per-pose floor, levels measured from the renderer and detector by benchmarks/plan.py), the robot
reports its pose with an effector-frame reading error of the simulator's repeatability, and the
calibration's recommended estimator (method 3 start, bad-pose test around the ML fit) fits.

Every seed draws its own candidate pool from one sampled workspace (poses usable under the true
camera), its own prior guess of camera_in_base (the planner's linearisation point), its own
random poses, hand-placement jitter and noise. The planner starts from no poses.
"""

from __future__ import annotations

import logging
import tempfile
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from itertools import repeat
from pathlib import Path

import numpy as np
import pandas as pd

from ..calibrate.ideal import measured_detection_noise, synthetic_pose_data
from ..calibrate.observations import PoseData
from ..calibrate.robust import reject_bad_poses
from ..calibrate.uncertainty import pose_information
from ..calibrate.weighting import NoiseModel
from ..core.camera import Camera
from ..core.lab import LAB_CAMERA_IN_BASE
from ..core.transforms import Transform
from ..detect.pipeline import detect_session
from ..session.load import load_session
from ..session.model import Detection, Plate
from ..sim import arm
from ..sim.render import THESIS_CHROMA_NOISE_SIGMA
from ..sim.scenarios import stream
from ..sim.simulate import simulate_session
from ..thesis.methods import method3_centres_pnp
from . import candidates as C
from .information import predicted_sigma, prior_information, simulator_noise
from .planner import MIN_CALIBRATION_POSES, Target, greedy

log = logging.getLogger("spotcal.plan")
STRATEGIES = ("planner", "random", "hand")
# The thesis-like spread: an operator sends the plate to the corners, the centre, the edge
# middles and then the gaps of the image (fractions of width, height), alternating the depth
# over the lab's 1.0-1.2 m and turning the plate a little each time.
HAND_SPOTS = (
    (0.2, 0.2),
    (0.8, 0.2),
    (0.8, 0.8),
    (0.2, 0.8),
    (0.5, 0.5),
    (0.5, 0.2),
    (0.8, 0.5),
    (0.5, 0.8),
    (0.2, 0.5),
    (0.35, 0.35),
    (0.65, 0.35),
    (0.65, 0.65),
    (0.35, 0.65),
    (0.35, 0.2),
    (0.65, 0.8),
    (0.2, 0.65),
    (0.8, 0.35),
)
HAND_DEPTHS_M = (1.0, 1.15)  # the lab's 1.0-1.2 m (sim.scenarios.LAB_DISTANCE_M), clear of the table
HAND_JITTER_PX = 15.0
HAND_SPIN_DEG = 20.0


@dataclass(frozen=True)
class Study:
    noise: NoiseModel
    seeds: int = 20
    first_seed: int = 0
    poses: int = 17
    pool: int = 250  # candidates the planner (and the random draw) chooses from, per seed
    frames: int = 10  # per pose, thesis pic_count
    prior_error: tuple[float, float] = (0.02, 1.0)  # the prior guess is off by this (m, deg)
    criterion: str = "a"
    target: Target = field(default_factory=Target)
    evaluate: tuple[int, ...] = (6, 7, 8, 10, 12, 14, 17)  # numbers of poses the true error is computed at


def hand_spread(cell: C.Cell, count: int, known: list[C.Candidate], rng) -> list[C.Candidate]:
    """The operator's poses: `HAND_SPOTS` with a hand's jitter, moved towards the image centre
    until usable (``known``: solved poses whose joint angles start the IK)."""
    chosen = []
    size = np.array([cell.camera.width, cell.camera.height], float)
    for k, spot in enumerate(HAND_SPOTS[:count]):
        depth = HAND_DEPTHS_M[k % len(HAND_DEPTHS_M)]
        spin = np.radians(HAND_SPIN_DEG * (-1) ** k)
        for shrink in np.repeat(np.linspace(1.0, 0.3, 8), 2):  # each step twice: a fresh jitter and IK start
            centre = size / 2 + shrink * (np.array(spot) - 0.5) * size + rng.normal(0, HAND_JITTER_PX, 2)
            found = C.candidate_at(cell, centre, depth, spin, np.zeros(3), C.ik_starts(cell, known, centre, depth, rng))
            if found is not None:
                chosen.append(found)
                break
    return chosen


def observe(effector_in_base, truth: C.Cell, noise: NoiseModel, frames: int, rng) -> PoseData:
    """Per-pose mean dot pixels and the robot's readings for true arm poses (N, 4, 4)."""
    return synthetic_pose_data(
        truth.camera_in_base,
        effector_in_base,
        truth.plate.in_effector,
        truth.camera,
        truth.plate.dots_in_plate_m,
        np.full(len(effector_in_base), frames),
        noise,
        rng,
    )


def recommended_estimate(data: PoseData, truth: C.Cell, pixel_px: float) -> Transform:
    """camera_in_base as `spotcal.calibrate.pipeline.calibrate` finds its recommended one (method 3
    start, then the bad-pose test around the ML all-dots fit), known plate_in_effector."""
    plate, camera = truth.plate, truth.camera
    start = method3_centres_pnp(data, camera, plate.in_effector)
    fit = reject_bad_poses(
        data.points(plate.dots_in_plate_m), camera, start.sensor, plate.in_effector, False, pixel_px
    )[2]
    return fit.sensor


def _strategy_poses(workspace, truth: C.Cell, study: Study, seed: int) -> dict[str, list[C.Candidate]]:
    rng = stream(seed, "pool")
    pool = [workspace[i] for i in rng.choice(len(workspace), min(study.pool, len(workspace)), replace=False)]
    guess = arm.offset_by(truth.camera_in_base, stream(seed, "prior"), *study.prior_error)
    info = pose_information(
        C.effector_matrices(pool),
        study.frames,
        guess,
        truth.plate.in_effector,
        truth.camera,
        truth.plate.dots_in_plate_m,
        study.noise,
    )
    planned = greedy(prior_information(6), info, study.poses, study.criterion, study.target)
    randomly = stream(seed, "random").choice(len(pool), study.poses, replace=False)
    return {
        "planner": [pool[i] for i in planned],
        "random": [pool[i] for i in randomly],
        "hand": hand_spread(truth, study.poses, workspace, stream(seed, "hand")),
    }


def _errors(poses: list[C.Candidate], truth: C.Cell, study: Study, rng) -> list[dict]:
    """True and predicted error after each number of poses in ``study.evaluate`` (nested prefixes)."""
    effector = C.effector_matrices(poses)
    data = observe(effector, truth, study.noise, study.frames, rng)
    info = pose_information(
        effector,
        study.frames,
        truth.camera_in_base,
        truth.plate.in_effector,
        truth.camera,
        truth.plate.dots_in_plate_m,
        study.noise,
    )
    rows = []
    for k in (k for k in study.evaluate if MIN_CALIBRATION_POSES <= k <= len(poses)):
        estimate = recommended_estimate(data.subset(np.arange(k)), truth, study.noise.pixel_px)
        error_m, error_deg = estimate.distance_to(truth.camera_in_base)
        sigma = predicted_sigma(prior_information(6) + info[:k].sum(axis=0))
        rows.append(
            {
                "poses": k,
                "translation_error_mm": error_m * 1e3,
                "rotation_error_deg": error_deg,
                "predicted_translation_mm": float(np.linalg.norm(sigma["translation_mm"])),
                "predicted_rotation_deg": float(np.linalg.norm(sigma["rotation_deg"])),
            }
        )
    return rows


def run_seed(workspace, truth: C.Cell, study: Study, seed: int) -> pd.DataFrame:
    """One seed: every strategy's true error against the number of poses."""
    rows = []
    for name, poses in _strategy_poses(workspace, truth, study, seed).items():
        for row in _errors(poses, truth, study, stream(seed, f"noise {name}")):
            rows.append({"seed": seed, "strategy": name, **row})
    return pd.DataFrame(rows)


def run_study(
    truth: C.Cell, study: Study, workspace_size: int = 600, workspace_seed: int = 0, jobs: int = 1
) -> pd.DataFrame:
    """All seeds, one row per (seed, strategy, poses); ``jobs`` processes share the seeds."""
    workspace = C.sample_candidates(truth, workspace_size, stream(workspace_seed, "workspace"))
    seeds = range(study.first_seed, study.first_seed + study.seeds)
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as pool:
            parts = list(pool.map(run_seed, repeat(workspace), repeat(truth), repeat(study), seeds))
    else:
        parts = [run_seed(workspace, truth, study, seed) for seed in seeds]
    return pd.concat(parts, ignore_index=True)


def summarise(results: pd.DataFrame) -> pd.DataFrame:
    """Median and quartiles of the true errors per strategy and number of poses."""
    grouped = results.groupby(["strategy", "poses"], sort=True)
    parts = {}
    for column in ("translation_error_mm", "rotation_error_deg"):
        for name, q in (("p25", 0.25), ("median", 0.5), ("p75", 0.75)):
            parts[f"{column}_{name}"] = grouped[column].quantile(q)
    parts["seeds"] = grouped.size()
    return pd.DataFrame(parts).reset_index()


def headline(summary: pd.DataFrame, planner_poses: int = 8, random_poses: int = 17) -> dict:
    """The issue's check: planner after ``planner_poses`` against random after ``random_poses`` (medians)."""

    def median(strategy, poses, column):
        row = summary[(summary["strategy"] == strategy) & (summary["poses"] == poses)]
        return float(row[f"{column}_median"].iloc[0])

    out = {}
    for column in ("translation_error_mm", "rotation_error_deg"):
        planner, random = median("planner", planner_poses, column), median("random", random_poses, column)
        out[column] = {
            f"planner_{planner_poses}": planner,
            f"random_{random_poses}": random,
            "no_worse": bool(planner <= random),
        }
    return out


def seed_spread(results: pd.DataFrame, planner_poses: int = 8, random_poses: int = 17, draws: int = 2000) -> dict:
    """How sure the check is, per error column: the 95 % interval of the ratio of medians (planner
    after ``planner_poses`` over random after ``random_poses``) when the seeds are resampled
    (bootstrap), and the fraction of seeds in which the planner's error is the smaller."""

    def errors(strategy, poses, column):
        rows = results[(results["strategy"] == strategy) & (results["poses"] == poses)]
        return rows.set_index("seed")[column].sort_index()

    rng = np.random.default_rng(0)
    out = {}
    for column in ("translation_error_mm", "rotation_error_deg"):
        planner, random = errors("planner", planner_poses, column), errors("random", random_poses, column)
        seeds = planner.index.intersection(random.index).to_numpy()
        samples = rng.choice(seeds, (draws, len(seeds)))
        ratios = np.median(planner.loc[samples.ravel()].to_numpy().reshape(samples.shape), axis=1) / np.median(
            random.loc[samples.ravel()].to_numpy().reshape(samples.shape), axis=1
        )
        out[column] = {
            "ratio_95": [float(v) for v in np.percentile(ratios, [2.5, 97.5])],
            "seeds_planner_better": float(np.mean(planner.loc[seeds] < random.loc[seeds])),
        }
    return out


# The lab at 1.0-1.2 m, and a still plate at 0.45 m where the planner likes to go, both with the
# colour noise that gives the thesis camera's jitter: the default lab session leaves it out only to
# keep its frames within the disk budget (docs/simulator.md), and without it the dots are a hundred
# times steadier than a real PAL camera's.
_CAMERA = {"frames": 10, "chroma_noise_sigma": THESIS_CHROMA_NOISE_SIGMA}
NOISE_SESSIONS = (("lab", {"poses": 6, **_CAMERA}), ("still", {"poses": 4, "distance_m": 0.45, **_CAMERA}))


def measure_noise(folder: Path) -> list[dict]:
    """Render and detect the `NOISE_SESSIONS`: per-frame scatter and per-pose floor of each, px."""
    levels = []
    for scenario, options in NOISE_SESSIONS:
        session_dir = simulate_session(folder / scenario, scenario, 1, **options)
        frames, _ = detect_session(load_session(session_dir), every_frame=True)
        pixel, floor = measured_detection_noise(frames, pd.read_csv(session_dir / "truth_dots.csv"))
        levels.append({"scenario": scenario, **options, "pixel_px": pixel, "floor_px": floor})
        log.info("detection noise %s %s: per frame %.4f px, floor %.4f px", scenario, options, pixel, floor)
    return levels


def study_results(
    seeds: int = 20,
    jobs: int = 1,
    criterion: str = "a",
    detection_px: tuple[float, float] | None = None,
    first_seed: int = 0,
) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    """Run the study on the simulated lab: (every seed's rows, the summary, the headline with the
    noise used and the planner-8 vs random-17 check). Detection noise: ``detection_px`` (per frame,
    floor) if given (a sensitivity run), else measured, the larger level of each kind."""
    levels = []
    if detection_px is None:
        with tempfile.TemporaryDirectory() as tmp:
            levels = measure_noise(Path(tmp))
        detection_px = (max(m["pixel_px"] for m in levels), max(m["floor_px"] for m in levels))
    noise = simulator_noise(*detection_px)
    truth = C.Cell(arm.lab_robot(), Camera(), Plate(), Detection(), LAB_CAMERA_IN_BASE)
    results = run_study(truth, Study(noise=noise, seeds=seeds, first_seed=first_seed, criterion=criterion), jobs=jobs)
    summary = summarise(results)
    check = headline(summary)
    for column, spread in seed_spread(results).items():
        check[column].update(spread)
    document = {
        "noise": noise.to_dict(),
        "measured": levels,
        "seeds": seeds,
        "first_seed": first_seed,
        "criterion": criterion,
        "check": check,
    }
    return results, summary, document
