"""The planner on real recorded poses (issue 27): does it pick poses that predict the others better
than random ones?

For each real session (jin2023_eyetobase, kuka2_eyeinhand under ../shared/real, made into sessions
and analysed by the workflow as benchmarks/real.py does), the poses its calibration kept are the
candidates. The planner (`spotcal.plan.general.choose_recorded`: the engine's information of the
target points each pose shows, the calibration's noise model, A-optimal, from the prior alone)
picks k of them greedily; ``--subsets`` random k-subsets are drawn beside. Each subset calibrates
(plain least squares on the pixels, sensor and mount, started at the full calibration's answer),
and the poses not chosen are predicted from their robot readings: the median held-out pixel error
(and millimetres) over their points. Printed per session and k: the planner's error, the random
subsets' median and quartiles, the ratio planner / random median and its 95 % bootstrap interval
(held-out poses resampled for the planner, subsets resampled for the random median).

The planner linearises at the calibration of all kept poses, with its noise levels: what it would
have after a first calibration; the pose it then picks depends on that estimate only through the
geometry of the views.

``--arm``: where the calibration chose an arm error model, the planner's information and criterion
carry its parameters (`general.arm_weights`, greedy's set improved by swaps: `planner.exchange`),
and each subset is fitted with it, its correction applied to the held-out readings.

    .venv/bin/python benchmarks/plan_real.py [--real ../shared/real] [--work DIR] [--subsets 200]
                                             [--k 6 8 10 15] [--seed 0] [--bootstrap 2000]
                                             [--arm] [--sessions NAME ...]

``--work``: the sessions and their results are made (and reused) there; default a temporary folder.
Exits 2 when the data is absent.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from real import BUILDERS, absent, make_sessions, real_folder, run_workflow

from spotcal.calibrate.arm import PLAIN, ArmCorrection
from spotcal.calibrate.observations import first_effector_per_pose
from spotcal.calibrate.points import POINT_COLUMNS, PointData, point_data
from spotcal.calibrate.refine import refine
from spotcal.calibrate.validation import prediction_errors
from spotcal.calibrate.weighting import NoiseModel
from spotcal.core.camera import Camera
from spotcal.core.tables import read_csv_checked
from spotcal.core.transforms import Transform
from spotcal.intrinsics.outputs import read_camera_json
from spotcal.plan.general import Scene, choose_recorded, scene_of
from spotcal.session.load import load_session

GOAL_K, GOAL_RATIO = 10, 1.0
SENSOR = {"eye_to_hand": "camera_in_base", "eye_in_hand": "camera_in_effector"}
MOUNT = {"eye_to_hand": "target_in_effector", "eye_in_hand": "target_in_base"}


@dataclass(frozen=True)
class Recorded:
    """A real session as the check uses it: the calibration's kept poses and its answer."""

    name: str
    data: PointData
    camera: Camera
    sensor: Transform
    mount: Transform
    estimate_mount: bool
    noise: NoiseModel
    scene: Scene
    arm: ArmCorrection | None = None  # the calibration's arm error model, where planned and fitted with it


def recorded(raw: Path, results: Path, with_arm: bool = False) -> Recorded:
    """The session's kept poses and its calibration; ``with_arm``: its arm error model too."""
    session = load_session(raw)
    calibration = json.loads((results / "calibration.json").read_text())
    table = read_csv_checked(results / "points.csv", POINT_COLUMNS, "run the detect stage first")
    data = point_data(table, first_effector_per_pose(session), session.target.points_m, session.setup)
    kept = calibration["methods"][calibration["method"]]["poses_used"]
    data = data.subset(np.flatnonzero(np.isin(data.poses, kept)))
    camera = read_camera_json(results / "camera.json")
    setup = session.setup
    sensor = Transform.from_matrix(calibration[SENSOR[setup]], *data.sensor_frames)
    mount = Transform.from_matrix(calibration[MOUNT[setup]], *data.mount_frames)
    noise = NoiseModel(**{k: calibration["uncertainty"]["noise_model"][k] for k in NoiseModel.__dataclass_fields__})
    scene = scene_of(
        setup,
        camera,
        sensor.matrix,
        mount.matrix,
        data.target_points_m,
        session.target.type,
        data.effector_in_base,
        cartesian=True,
    )
    model = calibration["arm_model"]
    arm = ArmCorrection.from_parameters(model["name"], model["parameters"]) if with_arm else None
    arm = None if model["name"] == PLAIN else arm
    estimate_mount = bool(calibration["target_mount_estimated"])
    return Recorded(raw.name, data, camera, sensor, mount, estimate_mount, noise, scene, arm)


def held_out(rec: Recorded, chosen) -> pd.DataFrame:
    """The held-out points' errors (`validation.prediction_errors`) of the least-squares fit on
    ``chosen`` (with the arm error model, where ``rec`` has one, fitted too and correcting the
    held-out readings, as `validation.leave_one_out` does)."""
    taken = rec.data.subset(np.sort(chosen))
    fit = refine(taken, rec.camera, rec.sensor, rec.mount, rec.estimate_mount, jacobian=False, arm=rec.arm)
    others = rec.data.subset(np.setdiff1d(np.arange(len(rec.data)), chosen))
    others = others if fit.arm is None else fit.arm.apply(others)
    return prediction_errors(others, rec.camera, fit.sensor, fit.mount)


def _median_by_pose(table: pd.DataFrame, poses) -> tuple[float, float]:
    """Median px and mm over the points of ``poses`` (repeats counted again: a bootstrap draw)."""
    groups = table.groupby("pose")
    picked = pd.concat([groups.get_group(p) for p in poses])
    return float(picked["error_px"].median()), float(picked["error_mm"].median())


def compare(rec: Recorded, k: int, subsets: int, rng, boots: int) -> dict:
    """The planner's k poses against ``subsets`` random k-subsets (module docstring)."""
    data, noise = rec.data, rec.noise
    order = choose_recorded(rec.scene, data.effector_in_base, k, data.frames, noise, rec.estimate_mount, "a", rec.arm)
    planned = held_out(rec, order)
    random_px, random_mm = np.array(
        [
            _median_by_pose(t, t["pose"].unique())
            for t in (held_out(rec, rng.choice(len(rec.data), k, replace=False)) for _ in range(subsets))
        ]
    ).T
    plan_px, plan_mm = _median_by_pose(planned, planned["pose"].unique())
    ratios = []
    poses = planned["pose"].unique()
    for _ in range(boots):
        px, _ = _median_by_pose(planned, rng.choice(poses, len(poses)))
        ratios.append(px / np.median(rng.choice(random_px, len(random_px))))
    low, high = np.percentile(ratios, [2.5, 97.5])
    return {
        "session": rec.name,
        "arm model": "plain" if rec.arm is None else rec.arm.name,
        "poses": len(rec.data),
        "k": k,
        "planner px": plan_px,
        "random px median": float(np.median(random_px)),
        "random px q25": float(np.percentile(random_px, 25)),
        "random px q75": float(np.percentile(random_px, 75)),
        "planner better than": float(np.mean(random_px > plan_px)),
        "ratio px": plan_px / float(np.median(random_px)),
        "ratio 95% low": float(low),
        "ratio 95% high": float(high),
        "planner mm": plan_mm,
        "random mm median": float(np.median(random_mm)),
        "ratio mm": plan_mm / float(np.median(random_mm)),
        "planned poses": " ".join(str(int(p)) for p in rec.data.poses[order]),
    }


def prepared(real: Path, work: Path) -> None:
    """The sessions under ``work``/raw and their results (the workflow) unless already there."""
    make_sessions(real, work)
    if not all((work / "results" / name / "calibration.json").is_file() for name in BUILDERS):
        run_workflow(work)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--real", type=Path, default=real_folder())
    parser.add_argument("--work", type=Path, help="make (and reuse) the sessions and results here")
    parser.add_argument("--subsets", type=int, default=200)
    parser.add_argument("--k", type=int, nargs="+", default=[6, 8, 10, 15])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--bootstrap", type=int, default=2000)
    parser.add_argument(
        "--arm",
        action="store_true",
        help="plan and fit with the arm error model each calibration chose (plain where it chose none)",
    )
    parser.add_argument("--sessions", nargs="+", default=list(BUILDERS), choices=list(BUILDERS))
    args = parser.parse_args()
    if absent(args.real):
        return 2
    with tempfile.TemporaryDirectory(prefix="spotcal-plan-real-") as tmp:
        work = args.work or Path(tmp)
        prepared(args.real, work)
        rows = []
        for name in args.sessions:
            rec = recorded(work / "raw" / name, work / "results" / name, args.arm)
            rng = np.random.default_rng(args.seed)
            rows += [compare(rec, k, args.subsets, rng, args.bootstrap) for k in args.k]
    table = pd.DataFrame(rows)
    pd.set_option("display.width", 250)
    print(table.drop(columns="planned poses").to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print()
    for row in rows:
        print(f"{row['session']} k={row['k']}: planned poses {row['planned poses']}")
    for row in rows:
        if row["k"] == GOAL_K:
            met = "met" if row["ratio px"] <= GOAL_RATIO else "NOT met"
            print(f"{row['session']}: ratio at k={GOAL_K} {row['ratio px']:.3f} (goal <= {GOAL_RATIO}): {met}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
