"""Calibration over many simulated lab sessions: is the reported 1σ honest, and how does the
error fall with the number of poses?

For every seed: simulate the lab scenario, detect and calibrate with the truth (the stages as the
workflow runs them: calibration.json's ``accuracy``). Prints, all measured in this run:
  * the fraction of true errors within the reported 1σ per component (expected ≈ 68 %), for the
    Jacobian (sandwich) σ and for the bootstrap σ;
  * the true error of method 3 (thesis, on the dots moved to their centres as the thesis analysis
    moves them) and of the engine's maximum-likelihood fit against the
    number of poses used (the first k detected poses, as an operator stopping early; the ML fit
    started at method 3, on the points moved to the discs' centres as the engine moved them, no
    bad-pose rejection);
  * the recommended estimate's error relative to both ideal-estimator bounds (bias-free, and with
    the detector's measured per-pose bias as floor; spotcal.calibrate.accuracy).

    .venv/bin/python benchmarks/calibrate.py --seeds 20
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from spotcal.calibrate.accuracy import BOUNDS
from spotcal.calibrate.observations import first_effector_per_pose, pose_data
from spotcal.calibrate.points import point_data
from spotcal.calibrate.refine import centred_on_discs, refine
from spotcal.calibrate.stage import calibrate
from spotcal.calibrate.weighting import estimate_noise
from spotcal.core.io import read_json
from spotcal.core.transforms import Transform
from spotcal.detect.stage import detect
from spotcal.paths import rule_files
from spotcal.session.load import load_session
from spotcal.session.truth import load_truth
from spotcal.sim import simulate_session
from spotcal.thesis.methods import centred_start, method3_centres_pnp

COMPONENTS = ["rx", "ry", "rz", "tx", "ty", "tz"]
POSE_COUNTS = (6, 8, 10, 12, 14, 17)


def prepare(folder: Path, seed: int, sim_options: dict, bootstrap: int, trials: int):
    """The session, its truth, its results folder and calibration.json (with ``accuracy``)."""
    raw = simulate_session(folder / "raw" / "lab", "lab", seed, **sim_options)
    results = folder / "results" / "lab"
    detect(**{**rule_files("detect", raw, results), "figures": None})
    files = {**rule_files("calibrate", raw, results), "figures": None}
    calibrate(**files, truth=[raw / "truth.yaml"], bootstrap=bootstrap, trials=trials)
    return load_session(raw), load_truth(raw), results, read_json(results / "calibration.json")


def by_pose_count(session, truth, results: Path, calibration: dict) -> dict[int, tuple[float, float, float, float]]:
    """k -> (method 3 mm, deg, ML mm, deg) on the first k detected poses."""
    plate, camera = session.plate, session.camera
    _, data, _ = centred_start(session, pose_data(session, results / "frames.csv")[0])  # as the thesis analysis
    table = pd.read_csv(results / "points.csv")
    points = point_data(table, first_effector_per_pose(session), session.target.points_m, session.setup, "", "plate")
    sensor = Transform.from_matrix(calibration["camera_in_base"], "camera", "base")
    mount = Transform.from_matrix(calibration["plate_in_effector"], "plate", "effector")
    points, _ = centred_on_discs(points, camera, sensor, mount, calibration["dot_radius_m"])
    pixel_px = 0.0 if np.isnan(points.pixel_px) else points.pixel_px
    out = {}
    for k in POSE_COUNTS:
        first = np.arange(min(k, len(data)))
        m3 = method3_centres_pnp(data.subset(first), camera, plate.in_effector).sensor
        plain = refine(points.subset(first), camera, m3, plate.in_effector, not plate.in_effector_known)
        ml, _ = estimate_noise(points.subset(first), camera, plain, pixel_px)
        out[k] = (
            *np.multiply(m3.distance_to(truth.camera_in_base), (1e3, 1)),
            *np.multiply(ml.sensor.distance_to(truth.camera_in_base), (1e3, 1)),
        )
    return out


def one_seed(seed: int, bootstrap: int, trials: int, sim_options: dict) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        session, truth, results, calibration = prepare(Path(tmp), seed, sim_options, bootstrap, trials)
        accuracy, sigma = calibration["accuracy"], calibration["uncertainty"]
        best = accuracy["methods"][accuracy["method"]]
        return {
            "error": np.r_[best["rotation_deg"], best["translation_mm"]],
            "sigma": np.r_[sigma["rotation_deg"], sigma["translation_mm"]],
            "boot": np.r_[sigma["bootstrap"]["rotation_deg"], sigma["bootstrap"]["translation_mm"]],
            "ratio": {
                name: [accuracy[f"recommended_over_{name}"][k] for k in ("translation", "rotation")] for name in BOUNDS
            },
            "floor_px": accuracy["ideal_with_detector_bias"]["noise"]["floor_px"],
            "by_k": by_pose_count(session, truth, results, calibration),
            "rejected": [r["pose"] for r in calibration["poses_rejected"]],
        }


def report(rows: list[dict]) -> None:
    error = np.abs([r["error"] for r in rows])
    print(f"\n{len(rows)} seeds; poses rejected in total: {sum(len(r['rejected']) for r in rows)}")
    print("fraction of |true error| within the reported 1σ (expected 0.68):")
    print("  component      " + "  ".join(f"{c:>5}" for c in COMPONENTS) + "    all")
    for name in ("sigma", "boot"):
        inside = error < np.array([r[name] for r in rows])
        label = "jacobian (CR3)" if name == "sigma" else "bootstrap     "
        print(f"  {label} " + "  ".join(f"{v:5.2f}" for v in inside.mean(axis=0)) + f"  {inside.mean():5.2f}")
    print(
        "recommended true error / ideal-estimator RMS (translation, rotation); an ideal estimator has a "
        "median of 0.87-0.89 (one draw of an error norm against its RMS) and an RMS of 1.00:"
    )
    for name, label in BOUNDS.items():
        ratios = np.array([r["ratio"][name] for r in rows])
        median, rms = np.median(ratios, axis=0), np.sqrt(np.mean(ratios**2, axis=0))
        print(
            f"  {label:40s} median {median[0]:.2f}, {median[1]:.2f}; RMS {rms[0]:.2f}, {rms[1]:.2f}; "
            f"seeds within 1.5x: {np.mean(ratios[:, 0] <= 1.5):.2f}, {np.mean(ratios[:, 1] <= 1.5):.2f}"
        )
    floors = [r["floor_px"] for r in rows]
    print(
        f"  detector per-pose bias (floor): median {np.median(floors):.4f} px, "
        f"range {min(floors):.4f}-{max(floors):.4f}"
    )
    print("true error against poses used (RMS over seeds):")
    print("  poses  method3_mm  method3_deg  ml_mm  ml_deg")
    for k in POSE_COUNTS:
        values = np.array([r["by_k"][k] for r in rows])
        rms = np.sqrt(np.mean(values**2, axis=0))
        print(f"  {k:5d}  {rms[0]:10.3f}  {rms[1]:11.4f}  {rms[2]:5.3f}  {rms[3]:6.4f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--bootstrap", type=int, default=100)
    parser.add_argument("--trials", type=int, default=50, help="ideal-estimator Monte-Carlo trials per seed")
    parser.add_argument(
        "--supersample",
        type=int,
        help="simulator sub-samples per pixel side (default: the "
        "simulator's); its anti-aliasing error is a per-pose dot bias (docs/calibration.md)",
    )
    args = parser.parse_args()
    sim_options = {} if args.supersample is None else {"supersample": args.supersample}
    rows = []
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        start = time.perf_counter()
        rows.append(one_seed(seed, args.bootstrap, args.trials, sim_options))
        e = rows[-1]["error"]
        print(
            f"seed {seed}: error rot {np.round(e[:3], 4)} deg, trans {np.round(e[3:], 3)} mm "
            f"rejected {rows[-1]['rejected']} ({time.perf_counter() - start:.0f} s)",
            flush=True,
        )
    report(rows)


if __name__ == "__main__":
    main()
