"""The planning study for boards (issue 27, `spotcal.plan.board_study`): after 8 poses, the
planner's against 8 random usable poses' true error of the sensor pose, a chessboard and a ChArUco
board, eye-to-hand and eye-in-hand, over ``--seeds`` seeds; and the planner's predicted 1σ against
the true error's spread. Goals: position ratio planner / random ≤ 0.75 (medians), predicted / true
within 0.7–1.4.

    .venv/bin/python benchmarks/plan_boards.py [--seeds 20] [--first-seed 0] [--count 8] [--csv FILE]

Prints the summary at ``--count`` poses and at every count the study computes; exits 1 when a goal
is missed (the table says which).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from spotcal.plan.board_study import BoardStudy, study_table, summary

RATIO_GOAL = 0.75
SPREAD_GOAL = (0.7, 1.4)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--count", type=int, default=8)
    parser.add_argument("--csv", type=Path, help="write every row of the study here")
    args = parser.parse_args()
    table = study_table(BoardStudy(seeds=args.seeds, first_seed=args.first_seed))
    if args.csv:
        table.to_csv(args.csv, index=False)
    pd.set_option("display.width", 250)
    for count in sorted(table["poses"].unique()):
        print(f"\nafter {count} poses")
        print(summary(table, count).to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    goals = summary(table, args.count)
    low, high = SPREAD_GOAL
    goals["met"] = (goals["ratio mm"] <= RATIO_GOAL) & goals["predicted / true mm"].between(low, high)
    print(f"\ngoals at {args.count} poses: ratio mm <= {RATIO_GOAL}, predicted / true mm in {low}-{high}")
    print(goals[["target", "setup", "ratio mm", "predicted / true mm", "met"]].to_string(index=False))
    return 0 if goals["met"].all() else 1


if __name__ == "__main__":
    sys.exit(main())
