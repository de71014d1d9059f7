"""Every target type the twin renders, in both setups, through the stages the workflow runs: is the
answer within 3x its 1σ of the truth? (issue 13: on >= 20 seeds each, coverage printed.)

For each board scenario x setup x seed: render the session (spotcal.sim), detect its points,
take or estimate the intrinsics, calibrate, and compare the recommended camera pose with the
simulator's truth, component by component (rotation about and shift along the pose's parent axes,
the 1σ's components).

    .venv/bin/python benchmarks/twin.py [--seeds 20] [--first-seed 100] [--jobs 2] [--types chessboard charuco]
        [--poses 12] [--estimate-intrinsics] [--out benchmarks/out/twin.csv]

Prints, per scenario and setup: seeds, within 1σ and 3σ (all six components, and per component),
the median true error (mm, deg), the median leave-one-pose-out error (px), and the method chosen.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from itertools import product
from pathlib import Path

import numpy as np
import pandas as pd

from spotcal.calibrate.stage import calibrate
from spotcal.detect.stage import detect
from spotcal.intrinsics.stage import estimate_intrinsics
from spotcal.paths import rule_files
from spotcal.sim import simulate_session
from spotcal.sim.options import BOARD_SCENARIOS

SETUPS = ("eye_to_hand", "eye_in_hand")


def one(scenario: str, setup: str, seed: int, poses: int, estimate: bool) -> dict:
    with tempfile.TemporaryDirectory(prefix="spotcal-twin-") as tmp:
        raw, results = Path(tmp) / "raw" / scenario, Path(tmp) / "results" / scenario
        simulate_session(raw, scenario, seed, setup=setup, poses=poses, camera_in_session=not estimate)
        detect(**{**rule_files("detect", raw, results), "figures": None})
        estimate_intrinsics(**{**rule_files("intrinsics", raw, results), "figures": None})
        truth = [raw / "truth.yaml", raw / "truth_points.csv"]
        camera = [results / "camera.json"]
        calibrate(
            **{**rule_files("calibrate", raw, results), "figures": None}, camera=camera, truth=truth, bootstrap=20
        )
        calibration = json.loads((results / "calibration.json").read_text())
    accuracy = calibration["accuracy"]
    error = accuracy["methods"][calibration["method"]]["sensor"]
    ratio = np.r_[
        accuracy["recommended_error_in_sigma"]["rotation"], accuracy["recommended_error_in_sigma"]["translation"]
    ]
    return {
        "scenario": scenario,
        "setup": setup,
        "seed": seed,
        "method": calibration["method"],
        "translation_error_mm": error["translation_error_mm"],
        "rotation_error_deg": error["rotation_error_deg"],
        "loo_px_median": calibration["validation"]["loo_px_median"],
        "worst_in_sigma": float(ratio.max()),
        **{f"in_sigma_{k}": float(v) for k, v in zip(("rx", "ry", "rz", "tx", "ty", "tz"), ratio)},
    }


def _one(args) -> dict:
    return one(*args)


def summary(rows: pd.DataFrame) -> pd.DataFrame:
    components = [c for c in rows.columns if c.startswith("in_sigma_")]
    out = []
    for (scenario, setup), part in rows.groupby(["scenario", "setup"], sort=True):
        out.append(
            {
                "scenario": scenario,
                "setup": setup,
                "seeds": len(part),
                "all six within 1σ": float((part["worst_in_sigma"] <= 1).mean()),
                "all six within 3σ": float((part["worst_in_sigma"] <= 3).mean()),
                "components within 1σ": float((part[components] <= 1).to_numpy().mean()),
                "components within 3σ": float((part[components] <= 3).to_numpy().mean()),
                "median error mm": float(part["translation_error_mm"].median()),
                "median error deg": float(part["rotation_error_deg"].median()),
                "median LOO px": float(part["loo_px_median"].median()),
                "method": ", ".join(f"{m} {n}" for m, n in part["method"].value_counts().items()),
            }
        )
    return pd.DataFrame(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=100)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--types", nargs="+", default=list(BOARD_SCENARIOS), choices=BOARD_SCENARIOS)
    parser.add_argument("--poses", type=int, default=12)
    parser.add_argument("--estimate-intrinsics", action="store_true", help="leave the camera out of session.yaml")
    parser.add_argument("--out", type=Path, default=Path("benchmarks/out/twin.csv"), help="every run's row")
    args = parser.parse_args()
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    tasks = [(t, s, seed, args.poses, args.estimate_intrinsics) for t, s, seed in product(args.types, SETUPS, seeds)]
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = pd.DataFrame(list(pool.map(_one, tasks)))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    rows.to_csv(args.out, index=False)
    pd.set_option("display.width", 220)
    print(summary(rows).to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    worst = rows.sort_values("worst_in_sigma", ascending=False).head(5)
    print(
        "\nworst seeds:\n"
        + worst[["scenario", "setup", "seed", "worst_in_sigma", "translation_error_mm"]].to_string(index=False)
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
