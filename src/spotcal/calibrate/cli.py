"""``spotcal calibrate SESSION``: camera_in_base of a calibration session from its detect and localise outputs."""

from __future__ import annotations

from ..paths import rule_files
from .stage import DEFAULT_BOOTSTRAP, calibrate_camera


def add_arguments(parser) -> None:
    parser.add_argument("--bootstrap", type=int, default=DEFAULT_BOOTSTRAP, help="bootstrap resamples over poses")
    parser.add_argument(
        "--figures",
        action="store_true",
        help="also the thesis analysis: methods 1-3, Table 1, Fig. 13-25 and thesis_figures.json",
    )


def run(args) -> int:
    out = args.results
    written = calibrate_camera(**rule_files("calibrate_camera", args.session, out), bootstrap=args.bootstrap)
    if args.figures:
        # matplotlib only with --figures: keeps the command line fast
        from ..thesis.stage import thesis_analysis

        raw = args.session
        truth = [raw / n for n in ("truth.yaml", "truth_dots.csv") if (raw / n).is_file()]
        names = ("frames.csv", "positions.csv", "pose_positions.csv", "incremental.csv", "thesis.json")
        files = {name.split(".")[0]: out / name for name in names}
        files |= {"calibration": out / "calibration.json", "figures": out / "thesis_figures.json"}
        written += thesis_analysis(session_yaml=raw / "session.yaml", **files, truth=truth)
    for path in written:
        print(path)
    return 0
