"""``spotcal plan SESSION``: propose the next arm poses that most reduce the predicted covariance of
camera_in_base, and say when the predicted 1σ meets the target (docs/planning.md)."""

from __future__ import annotations

from pathlib import Path

from ..paths import rule_files
from .general import DEPTH_MARGIN, HULL_MARGIN_M
from .planner import CRITERIA
from .stage import plan_poses


def add_arguments(parser) -> None:
    parser.add_argument("--count", type=int, help="poses to propose (default: until the target is met, at most 20)")
    parser.add_argument("--target-mm", type=float, default=1.0, help="stop when every translation 1σ is below this")
    parser.add_argument("--target-deg", type=float, default=0.1, help="and every rotation 1σ below this")
    parser.add_argument("--seed", type=int, default=0, help="seed of the candidate poses drawn")
    parser.add_argument("--candidates", type=int, default=150, help="candidate poses to choose from")
    parser.add_argument(
        "--criterion", choices=CRITERIA, default="a", help="a: A-optimal in target units (default); d: D-optimal"
    )
    parser.add_argument(
        "--robot", help="the arm's URDF where session.yaml names none (irp6p, irp6ot: the thesis's IRp-6 models)"
    )
    parser.add_argument("--robot-frame", help="the URDF link whose pose poses.csv gives (default: session's, effector)")
    parser.add_argument(
        "--camera",
        type=Path,
        help="YAML with the camera block (width, height, fx, fy, cx, cy, dist) where session.yaml has none, "
        "and optionally in_base: a rough camera_in_base (4x4, m) to plan before the first calibration",
    )
    parser.add_argument(
        "--hull-margin-m",
        type=float,
        default=HULL_MARGIN_M,
        help="a board session with Cartesian readings: candidates at most this far outside the recorded positions' "
        f"hull (default {HULL_MARGIN_M:g} m)",
    )
    parser.add_argument(
        "--depth-margin",
        type=float,
        default=DEPTH_MARGIN,
        help=f"a board session: the range of target distances seen, widened by this fraction each way "
        f"(default {DEPTH_MARGIN:g})",
    )
    parser.add_argument("--out", type=Path, help="plan table (default <results-dir>/<name>/plan.csv)")


def run(args) -> int:
    results = args.results
    files = rule_files("plan_poses", args.session, results)
    out = files["plan"] = args.out or files["plan"]
    lines = plan_poses(
        **files,
        planned=args.count,
        target_mm=args.target_mm,
        target_deg=args.target_deg,
        seed=args.seed,
        candidates=args.candidates,
        criterion=args.criterion,
        robot=args.robot,
        robot_frame=args.robot_frame,
        camera=args.camera,
        hull_margin_m=args.hull_margin_m,
        depth_margin=args.depth_margin,
    )
    for line in lines:
        print(line)
    print(out)
    return 0
