"""``spotcal localise SESSION``: positions.csv and pose_positions.csv (and optionally the figures)."""

from __future__ import annotations

from ..paths import rule_files
from .stage import localise_dots, localise_figures
from .thesis import START_POINTS


def add_arguments(parser) -> None:
    parser.add_argument(
        "--no-undistort",
        action="store_true",
        help="ignore lens distortion as the thesis did (costs millimetres; docs/localisation.md)",
    )
    parser.add_argument(
        "--starts",
        choices=START_POINTS,
        default="thesis",
        help="Nelder-Mead start points: the thesis's eq. 27-32, or also both IPPE poses",
    )
    parser.add_argument("--figures", action="store_true", help="also write the Fig. 13-18 / accuracy figures")


def run(args) -> int:
    raw, out = args.session, args.results
    files = rule_files("localise_dots", raw, out)
    positions, poses = localise_dots(**files, undistort=not args.no_undistort, starts=args.starts)
    if args.figures:
        truth = [raw / "truth.yaml"] if (raw / "truth.yaml").is_file() else []
        localise_figures(**rule_files("localise_figures", raw, out), truth=truth)
    print(f"{args.session.name}: {len(positions)} frames, {len(poses)} poses localised -> {out}")
    return 0
