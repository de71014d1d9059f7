"""``spotcal calibrate SESSION``: camera_in_base of a calibration session from its detect and localise outputs."""

from __future__ import annotations

from ..paths import rule_files
from .stage import DEFAULT_BOOTSTRAP, calibrate_camera


def add_arguments(parser) -> None:
    parser.add_argument("--bootstrap", type=int, default=DEFAULT_BOOTSTRAP, help="bootstrap resamples over poses")
    parser.add_argument("--figures", action="store_true", help="also Fig. 22-25, Table 1 and calibrate_figures.json")


def run(args) -> int:
    out = args.results
    written = calibrate_camera(**rule_files("calibrate_camera", args.session, out), bootstrap=args.bootstrap)
    if args.figures:
        # matplotlib only with --figures: keeps the command line fast
        from .figures_stage import calibrate_figures

        accuracy = [out / "accuracy.json"] if (out / "accuracy.json").is_file() else []
        written.append(calibrate_figures(**rule_files("calibrate_figures", args.session, out), accuracy=accuracy))
    for path in written:
        print(path)
    return 0
