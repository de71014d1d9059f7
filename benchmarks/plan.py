"""Next-best-pose planner against random reachable poses and a thesis-like hand spread (issue 8).

1. Measures the detection noise the study uses: renders small simulated sessions (the lab at
   1.0-1.2 m, a still plate at 0.45 m where the planner likes to go), detects them and compares
   with the true dot pixels (per-frame scatter and per-pose floor; the larger of each is used).
2. Runs `spotcal.plan.study` over the seeds: true camera_in_base error against the number of
   poses for each strategy, at the dot-pixel level, with the calibration's recommended estimator.
3. Writes results/plan_study/{study.csv, tables/plan_study.csv, headline.json, plots/plan_study.png,
   plan_study_figures.json} and prints the table and the check "planner after 8 poses is no
   worse than random after 17" (medians), whatever it says.

Usage: .venv/bin/python benchmarks/plan.py [--seeds 20] [--jobs 2] [--out results/plan_study]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import pandas as pd

from spotcal.detect.pipeline import detect_session
from spotcal.io import write_csv, write_json
from spotcal.plan import candidates as C
from spotcal.plan import study as S
from spotcal.plots.plan import plot_study, save_figure
from spotcal.session import Camera, Detection, Plate, load_session
from spotcal.sim import arm, scene, simulate_session

NOISE_SESSIONS = (("lab", {"poses": 6, "frames": 10}), ("still", {"poses": 4, "frames": 10, "distance_m": 0.45}))


def measure_noise(folder: Path) -> tuple[float, float]:
    levels = []
    for scenario, options in NOISE_SESSIONS:
        session_dir = simulate_session(folder / scenario, scenario, 1, **options)
        frames, _ = detect_session(load_session(session_dir), every_frame=True)
        pixel, floor = S.measured_detection_noise(frames, pd.read_csv(session_dir / "truth_dots.csv"))
        print(f"detection noise, {scenario} {options}: per frame {pixel:.4f} px, per-pose floor {floor:.4f} px")
        levels.append((pixel, floor))
    return max(p for p, _ in levels), max(f for _, f in levels)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--criterion", default="a", choices=("a", "d"))
    parser.add_argument("--out", type=Path, default=Path("results/plan_study"))
    args = parser.parse_args()
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        pixel, floor = measure_noise(Path(tmp))
    noise = S.simulator_noise(pixel, floor)
    print(f"study noise: {noise}")
    truth = C.Cell(arm.lab_robot(), Camera(), Plate(), Detection(), scene.LAB_CAMERA_IN_BASE)
    study = S.Study(noise=noise, seeds=args.seeds, criterion=args.criterion)
    results = S.run_study(truth, study, jobs=args.jobs)
    summary = S.summarise(results)
    headline = S.headline(summary)
    write_csv(args.out / "study.csv", results)
    write_csv(args.out / "tables" / "plan_study.csv", summary)
    write_json(args.out / "headline.json", {"noise": noise.to_dict(), "seeds": args.seeds, "criterion": args.criterion,
                                            "check": headline})
    save_figure(plot_study(summary), args.out / "plots" / "plan_study.png")
    write_json(args.out / "plan_study_figures.json", [{
        "file": "plots/plan_study.png", "title": "Planned poses against random and hand-chosen ones (simulated)",
        "caption": f"True error of camera_in_base against the number of poses, median and quartiles over {args.seeds} "
                   "seeds, dot-pixel simulation with the measured detection noise and the simulator's robot "
                   "repeatability, fitted by the recommended estimator (docs/planning.md)."}])
    pd.set_option("display.width", 200)
    print(summary.to_string(index=False, float_format=lambda v: f"{v:.4f}"))
    for column, check in headline.items():
        print(f"{column}: planner after 8 poses {check['planner_8']:.4f}, random after 17 {check['random_17']:.4f}, "
              f"ratio {check['planner_8'] / check['random_17']:.2f}: {'no worse' if check['no_worse'] else 'WORSE'}")
    print(f"wrote {args.out}; {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
