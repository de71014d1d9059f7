"""``spotcal calibrate``: camera_in_base of a calibration session from its detect and localise outputs."""

from __future__ import annotations

from pathlib import Path


def add_arguments(parser) -> None:
    from .calibrate.stages import DEFAULT_BOOTSTRAP

    parser.add_argument("session", type=Path, help="session folder (data/raw/<name>)")
    parser.add_argument("--results-dir", type=Path, default=Path("results"),
                        help="results root; inputs and outputs are <results-dir>/<name>/")
    parser.add_argument("--bootstrap", type=int, default=DEFAULT_BOOTSTRAP, help="bootstrap resamples over poses")
    parser.add_argument("--figures", action="store_true", help="also Fig. 22-25, Table 1 and calibrate_figures.json")


def run(args) -> int:
    from .calibrate.stages import calibrate_stage, figures_stage

    folder = args.results_dir / args.session.name
    written = calibrate_stage(args.session, folder / "frames.csv", folder / "pose_positions.csv", folder, args.bootstrap)
    if args.figures:
        written.append(figures_stage(args.session, folder / "pose_positions.csv", folder))
    for path in written:
        print(path)
    return 0
