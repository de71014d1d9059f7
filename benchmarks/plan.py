"""Next-best-pose planner against random reachable poses and a thesis-like hand spread (issue 8).

Measures the detection noise from rendered and detected simulated sessions, runs
`spotcal.plan.study` over the seeds (true camera_in_base error against the number of poses, at
the dot-pixel level, the calibration's recommended estimator), writes results/plan_study/
(`spotcal.plan.stage`) and prints the table and the check "planner after 8 poses is no
worse than random after 17" (medians), whatever it says.

Usage: .venv/bin/python benchmarks/plan.py [--seeds 20] [--first-seed 0] [--jobs 2] [--criterion a|d]
                                          [--out results/plan_study]
       [--detection-px FRAME FLOOR]   (e.g. 0.5 0.1: a real camera's dot jitter instead of the simulator's)
       [--ship]   (compute it and write it as the package's shipped study, src/spotcal/plan/shipped_study/)

The default configuration's study ships with the package and other configurations are cached
(`spotcal.core.cache`): `SPOTCAL_CACHE=off` with parameters other than the defaults computes afresh.
"""

from __future__ import annotations

import argparse
import logging
import shutil
import time
from pathlib import Path

import pandas as pd

from spotcal.core.cache import write_entry
from spotcal.plan.stage import SHIPPED_STUDY, plan_study
from spotcal.plan.study import study_results


def ship(args) -> None:
    """The study computed with these arguments, written as the package's shipped study."""
    parameters = {
        "seeds": args.seeds,
        "criterion": args.criterion,
        "detection_px": args.detection_px,
        "first_seed": args.first_seed,
    }
    results, _, document = study_results(args.seeds, args.jobs, args.criterion, args.detection_px, args.first_seed)
    shutil.rmtree(SHIPPED_STUDY, ignore_errors=True)
    write_entry(SHIPPED_STUDY, {"parameters": parameters}, results, document)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=0, help="seeds first-seed .. first-seed+seeds-1")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--criterion", default="a", choices=("a", "d"))
    parser.add_argument("--out", type=Path, default=Path("results/plan_study"))
    parser.add_argument(
        "--detection-px",
        type=float,
        nargs=2,
        metavar=("FRAME", "FLOOR"),
        help="use these detection levels instead of measuring them (a sensitivity run)",
    )
    parser.add_argument("--ship", action="store_true", help="write it as the package's shipped study")
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    start = time.perf_counter()
    if args.ship:
        ship(args)
    out = args.out
    headline = plan_study(
        out / "plan_study_figures.json",
        out / "plots" / "plan_study.png",
        out / "tables" / "plan_study.csv",
        out / "headline.json",
        args.seeds,
        args.criterion,
        args.jobs,
        args.detection_px,
        args.first_seed,
    )
    summary = pd.read_csv(out / "tables" / "plan_study.csv")
    print(f"study noise: {headline['noise']}")
    pd.set_option("display.width", 220)
    print(summary.to_string(index=False, float_format=lambda v: f"{v:.4f}"))
    for column, check in headline["check"].items():
        print(
            f"{column}: planner after 8 poses {check['planner_8']:.4f}, random after 17 {check['random_17']:.4f}, "
            f"ratio {check['planner_8'] / check['random_17']:.2f}: {'no worse' if check['no_worse'] else 'WORSE'}; "
            f"95 % over seeds {check['ratio_95'][0]:.2f}-{check['ratio_95'][1]:.2f}, "
            f"planner better in {check['seeds_planner_better']:.0%} of seeds"
        )
    print(f"wrote {args.out}; {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
