"""``spotcal thesis SESSION``: the thesis's analysis of a four-dot session (after ``spotcal detect``,
and for a calibration session ``spotcal calibrate``): the Nelder–Mead positions with Fig. 13–18,
methods 1–3 with the incremental PnP, Table 1 and Fig. 22–25, or a dot search's Table 2."""

from __future__ import annotations

from ..localise.thesis import START_POINTS
from ..paths import rule_files
from ..session.outline import outline
from .stage import thesis_analysis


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


def run(args) -> int:
    raw, out = args.session, args.results
    found = outline(raw)
    rule = "thesis_calibration" if found.kind == "calibration" else "thesis_static"
    named = args.results_dir / found.calibration / "calibration.json" if found.calibration else None
    truth = [raw / "truth.yaml"] if found.truth else []
    written = thesis_analysis(
        **rule_files(rule, raw, out),
        named_calibration=[named] if named is not None and named.is_file() else [],
        truth=truth,
        undistort=not args.no_undistort,
        starts=args.starts,
    )
    for path in written:
        print(path)
    return 0
