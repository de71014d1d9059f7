"""The general calibration engine on twin rigs with known truth, both setups (issue 13 items 4-5).

    .venv/bin/python benchmarks/engine.py [--seeds 20] [--poses 15]

Per setup and seed: a random rig (`spotcal.calibrate.synthetic`: a 6 x 4 board at ~0.8 m, 15 arm
poses, 10 % of the points missing), observations with a ChArUco detector's 0.1 px per pose and a
good arm's reading error (0.2 mm, 0.02° per axis, effector frame), then `calibrate_points`. Prints
how often the recommended estimate lies within 1σ and 3σ of the truth per component (coverage;
0.68 and 0.997 for a right 1σ), the true errors of the ML fit, the plain least squares and the
best closed form, how often the recommended one was the ML fit, the leave-one-pose-out pixels,
the seconds each calibration took; and, on rigs seen by a 3-D camera (0.3 mm depth noise),
whether fitting the depths too helps the ML fit.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # before numpy is imported: BLAS threads on a shared 2-core machine only contend

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from spotcal.calibrate.closed_forms import HAND_EYE, ROBOT_WORLD  # noqa: E402
from spotcal.calibrate.point_pipeline import RECOMMENDED, REPROJECTION, calibrate_points  # noqa: E402
from spotcal.calibrate.refine import local_error  # noqa: E402
from spotcal.calibrate.synthetic import random_rig, synthetic_point_data  # noqa: E402
from spotcal.calibrate.validation import headline  # noqa: E402
from spotcal.calibrate.weighting import NoiseModel  # noqa: E402

ARM = NoiseModel(0.0, 0.1, 2e-4, np.radians(0.02))
COMPONENTS = ["rx", "ry", "rz", "tx", "ty", "tz"]


def error_mm(estimate, truth) -> float:
    return estimate.sensor.distance_to(truth)[0] * 1e3


def one(setup: str, seed: int, poses: int) -> dict:
    rng = np.random.default_rng(seed)
    rig = random_rig(setup, rng, poses=poses)
    data = synthetic_point_data(rig, ARM, rng, missing=0.1)
    start = time.process_time()
    result = calibrate_points(f"{setup} {seed}", data, rig.camera, bootstrap_samples=0)
    seconds = time.process_time() - start
    sigma = np.sqrt(np.diag(result.covariance)[:6])
    closed = [error_mm(result.estimates[n], rig.sensor) for n in (*HAND_EYE, *ROBOT_WORLD) if n in result.estimates]
    return {
        "ratio": np.abs(local_error(result.recommended.sensor, rig.sensor)) / sigma,
        "ml_mm": error_mm(result.estimates[RECOMMENDED], rig.sensor),
        "ls_mm": error_mm(result.estimates[REPROJECTION], rig.sensor),
        "closed_mm": min(closed),
        "chose_ml": result.method == RECOMMENDED,
        "loo_px": headline(result.validation)["loo_px_median"],
        "seconds": seconds,
    }


def with_depths(setup: str, seed: int, poses: int) -> tuple[float, float]:
    """True error (mm) of the ML fit without and with the 3-D camera's depths."""
    rng = np.random.default_rng(seed)
    rig = random_rig(setup, rng, poses=poses)
    data = synthetic_point_data(rig, ARM, rng, missing=0.1, depth_m=3e-4)
    return tuple(
        error_mm(
            calibrate_points("d", data, rig.camera, bootstrap_samples=0, depth=d).estimates[RECOMMENDED], rig.sensor
        )
        for d in (False, True)
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--poses", type=int, default=15)
    parser.add_argument("--depth-seeds", type=int, default=5)
    args = parser.parse_args()
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    for setup in ("eye_to_hand", "eye_in_hand"):
        rows = [one(setup, seed, args.poses) for seed in seeds]
        ratios = np.array([r["ratio"] for r in rows])
        print(f"\n{setup}: {len(rows)} seeds, {args.poses} poses, 24 points each (10 % missing)")
        print("  component           " + "  ".join(f"{c:>5}" for c in COMPONENTS) + "    all")
        for k in (1, 3):
            inside = ratios < k
            print(
                f"  within {k}σ (coverage) "
                + "  ".join(f"{v:5.2f}" for v in inside.mean(axis=0))
                + f"  {inside.mean():5.2f}"
            )
        print(f"  seeds with every component within 3σ: {np.mean((ratios < 3).all(axis=1)):.2f}")
        for key, label in (("ml_mm", "ML fit"), ("ls_mm", "plain least squares"), ("closed_mm", "best closed form")):
            values = np.array([r[key] for r in rows])
            rms = np.sqrt(np.mean(values**2))
            print(f"  true camera position error, {label:20s}: median {np.median(values):.3f} mm, RMS {rms:.3f} mm")
        chose, loo, seconds = (np.array([r[k] for r in rows]) for k in ("chose_ml", "loo_px", "seconds"))
        print(
            f"  recommended = ML fit in {chose.mean():.2f} of seeds; leave-one-pose-out median "
            f"{np.median(loo):.3f} px; {seconds.mean():.1f} s CPU per calibration"
        )
        depth = np.array([with_depths(setup, seed, args.poses) for seed in seeds[: args.depth_seeds]])
        without, with_ = np.sqrt(np.mean(depth**2, axis=0))
        print(
            f"  with a 3-D camera (0.3 mm depth noise), ML fit's true error over {len(depth)} seeds: "
            f"pixels only RMS {without:.3f} mm, pixels and depths {with_:.3f} mm"
        )


if __name__ == "__main__":
    main()
