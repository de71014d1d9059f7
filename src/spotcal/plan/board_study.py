"""The planning study for boards (issue 27): planner-chosen poses against random usable ones, a
chessboard and a ChArUco board, eye-to-hand and eye-in-hand, by the TRUE error of the sensor pose.

It works at the level of the board's points, not images, to stay cheap (as the plate's study,
`spotcal.plan.study`, works at the level of dot pixels): every seed draws a synthetic rig
(`spotcal.calibrate.synthetic.random_rig`: a random sensor and mount, the twin's camera model) and
a pool of `POOL` usable poses (the board seen at 0.45–1.2 m, tilted up to 45°, anywhere in the
image: a chessboard wholly inside it, a ChArUco board with at least the corners its detector
needs, `spotcal.detect.boards.MIN_POINTS`). The planner (`general.choose_recorded`, the engine's
information, A-optimal from the prior alone) and a uniform random draw each take their poses from
that pool. The points are projected through the lens model, Gaussian detection noise and the
arm's effector-frame reading error are added (`NOISE`: the twin's repeatability), and the
calibration's ML fit for known noise levels (`weighting.fit_with_noise`, sensor and mount) fits
the poses taken. The planner never sees the truth: it linearises, and tests which points a pose
shows, at a guess of sensor and mount each `GUESS_ERROR` off.

No arm limits the pool (the synthetic rig has no URDF): "random usable" means what the planner
may choose from. The planner is given the noise levels the observations are drawn with, as a
first calibration's ML noise model would estimate them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..calibrate.ideal import noisy_readings
from ..calibrate.points import PointData
from ..calibrate.refine import camera_points, local_error, perturbed, points_in_parent
from ..calibrate.synthetic import CAMERA, Views, board_points, random_rig
from ..calibrate.weighting import NoiseModel, fit_with_noise
from ..core.camera import project_px
from ..core.lab import REPEATABILITY_DEG, REPEATABILITY_M
from ..core.transforms import Transform
from . import general as G
from .information import predicted_sigma, prior_information

TARGETS = {"chessboard": board_points(9, 6, 0.025), "charuco": board_points(7, 4, 0.03)}
SETUPS = ("eye_to_hand", "eye_in_hand")
STRATEGIES = ("planner", "random")
POOL = 200
DISTANCE_M = 0.8
VIEWS = {"spread": 0.9, "depth_range": (0.55, 1.5), "max_tilt_deg": 45.0}
NOISE = NoiseModel(0.1, 0.03, REPEATABILITY_M, float(np.radians(REPEATABILITY_DEG)))
GUESS_ERROR = (0.02, 1.0)  # m, deg: the planner's guess of sensor and mount, each this far off the truth
COUNTS = (6, 8, 12)  # poses after which the true error is computed


@dataclass(frozen=True)
class BoardStudy:
    seeds: int = 20
    first_seed: int = 0
    counts: tuple[int, ...] = COUNTS
    pool: int = POOL
    noise: NoiseModel = NOISE
    criterion: str = "a"


def _guess(truth: Transform, rng) -> Transform:
    """``truth`` turned and shifted by `GUESS_ERROR` in random directions."""
    directions = rng.normal(size=(2, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    x6 = np.r_[np.radians(GUESS_ERROR[1]) * directions[0], GUESS_ERROR[0] * directions[1]]
    return Transform.from_matrix(perturbed(truth.matrix, x6), truth.child, truth.parent)


def observed(rig, seen, noise: NoiseModel, rng) -> PointData:
    """The rig's points where ``seen`` (N, M), with detection noise, and noisy robot readings."""
    in_camera = camera_points(rig.sensor.matrix, points_in_parent(rig.chain(), rig.mount.matrix, rig.target_points_m))
    sigma = np.hypot(noise.pixel_px, noise.floor_px)
    pixels = project_px(rig.camera, in_camera) + rng.normal(size=(*seen.shape, 2)) * sigma
    pixels[~seen] = np.nan
    n = len(seen)
    readings = noisy_readings(rig.effector_in_base, noise, rng)
    return PointData(np.arange(n), readings, pixels, np.ones(n, int), rig.target_points_m, rig.setup)


def pool_scene(rig, target: str, sensor: Transform, mount: Transform) -> G.Scene:
    """The `general.Scene` of ``rig``'s pool under (``sensor``, ``mount``): its limits the pool's own."""
    points = rig.target_points_m
    return G.scene_of(rig.setup, rig.camera, sensor.matrix, mount.matrix, points, target, rig.effector_in_base, False)


def run(seed: int, target: str, setup: str, study: BoardStudy = BoardStudy()) -> list[dict]:
    """One seed's rows: per strategy and count, the true and predicted errors of the sensor pose."""
    rng = np.random.default_rng([seed, list(TARGETS).index(target), SETUPS.index(setup)])
    points = TARGETS[target]
    views = Views(needed=G.needed_points(target, len(points)), **VIEWS)
    rig = random_rig(setup, rng, study.pool, CAMERA, points, DISTANCE_M, views)
    sensor, mount = _guess(rig.sensor, rng), _guess(rig.mount, rng)
    guessed, true_scene = pool_scene(rig, target, sensor, mount), pool_scene(rig, target, rig.sensor, rig.mount)
    offer = G.information(guessed, rig.effector_in_base, 1, study.noise, True)
    data = observed(rig, G.in_view(true_scene, rig.effector_in_base), study.noise, rng)
    picks = {
        "planner": G.choose_recorded(guessed, rig.effector_in_base, max(study.counts), 1, study.noise, True),
        "random": list(rng.permutation(study.pool)[: max(study.counts)]),
    }
    rows = []
    for strategy, order in picks.items():
        for count in study.counts:
            chosen = np.sort(order[:count])
            fit = fit_with_noise(data.subset(chosen), CAMERA, sensor, mount, True, study.noise, jacobian=False)
            error = local_error(fit.sensor, rig.sensor)
            sigma = predicted_sigma(prior_information(12) + offer[chosen].sum(axis=0))
            rows.append(
                {
                    "seed": seed,
                    "target": target,
                    "setup": setup,
                    "strategy": strategy,
                    "poses": count,
                    "position_mm": float(np.linalg.norm(error[3:]) * 1e3),
                    "rotation_deg": float(np.degrees(np.linalg.norm(error[:3]))),
                    "predicted_position_mm": float(np.linalg.norm(sigma["translation_mm"])),
                    "predicted_rotation_deg": float(np.linalg.norm(sigma["rotation_deg"])),
                }
            )
    return rows


def study_table(study: BoardStudy = BoardStudy()) -> pd.DataFrame:
    """Every seed, target, setup, strategy and count (`run`)."""
    seeds = range(study.first_seed, study.first_seed + study.seeds)
    return pd.DataFrame([row for t in TARGETS for s in SETUPS for seed in seeds for row in run(seed, t, s, study)])


def summary(table: pd.DataFrame, count: int = 8) -> pd.DataFrame:
    """Per target and setup after ``count`` poses: the median true position and rotation error of
    each strategy, the planner / random ratios, and the planner's predicted 1σ against the true
    error's spread (RMS of the true error norm over the RMS of its predicted norm: E|e|² = tr Σ)."""
    rows = []
    at = table[table["poses"] == count]
    for (target, setup), group in at.groupby(["target", "setup"], sort=False):
        medians = group.groupby("strategy")[["position_mm", "rotation_deg"]].median()
        planned = group[group["strategy"] == "planner"]
        rows.append(
            {
                "target": target,
                "setup": setup,
                "poses": count,
                "seeds": len(planned),
                "planner mm": medians.loc["planner", "position_mm"],
                "random mm": medians.loc["random", "position_mm"],
                "ratio mm": medians.loc["planner", "position_mm"] / medians.loc["random", "position_mm"],
                "planner deg": medians.loc["planner", "rotation_deg"],
                "random deg": medians.loc["random", "rotation_deg"],
                "ratio deg": medians.loc["planner", "rotation_deg"] / medians.loc["random", "rotation_deg"],
                "predicted / true mm": _rms(planned["predicted_position_mm"]) / _rms(planned["position_mm"]),
                "predicted / true deg": _rms(planned["predicted_rotation_deg"]) / _rms(planned["rotation_deg"]),
            }
        )
    return pd.DataFrame(rows)


def _rms(values) -> float:
    return float(np.sqrt(np.mean(np.square(values))))
