"""``spotcal target OUT``: OUT.pdf and OUT.svg of a target, to print at 100 %, from the options or
from a session's session.yaml (``--session``)."""

from __future__ import annotations

import sys
from pathlib import Path

from ..core.errors import SessionError
from .sheet import PAPERS_MM, DoesNotFit, make_sheet, write_sheet
from .spec import checked_target, spec_from_session

TYPES = ("four_dots", "chessboard", "charuco", "circles", "asymmetric_circles")
EXIT_REFUSED = 2


def add_arguments(parser) -> None:
    parser.add_argument("out", type=Path, metavar="OUT", help="writes OUT.pdf and OUT.svg (.pdf, .svg dropped)")
    parser.add_argument("--session", type=Path, help="take the target from this session folder's session.yaml")
    parser.add_argument("--type", choices=TYPES, default="four_dots", help="target type (default four_dots)")
    parser.add_argument("--pattern", type=int, nargs=2, metavar=("COLS", "ROWS"), help="inner corners or circles")
    parser.add_argument("--square", type=float, help="chessboard, charuco: square side, metres")
    parser.add_argument("--marker", type=float, help="charuco: marker side, metres")
    parser.add_argument("--dictionary", help="charuco: OpenCV dictionary, e.g. DICT_5X5_100")
    parser.add_argument("--legacy", action="store_true", help="charuco: OpenCV's pattern before 4.6")
    parser.add_argument("--spacing", type=float, help="circle grids: spacing, metres")
    parser.add_argument("--side", type=float, help="four_dots: dot spacing a, metres (default the thesis's 0.07)")
    parser.add_argument("--setup", choices=("eye_to_hand", "eye_in_hand"), default="eye_to_hand")
    parser.add_argument("--paper", choices=sorted(PAPERS_MM), default="A4", help="paper size (default A4)")


def spec_from_args(args) -> dict:
    spec = {"type": args.type}
    for key in ("pattern", "square", "marker", "dictionary", "spacing", "side"):
        value = getattr(args, key)
        if value is not None:
            spec[key] = list(value) if key == "pattern" else value
    if args.legacy:
        spec["legacy"] = True
    return spec


def run(args) -> int:
    try:
        if args.session is not None:
            spec, setup = spec_from_session(args.session)
            target = checked_target(spec, setup, args.session / "session.yaml")
        else:
            spec, setup = spec_from_args(args), args.setup
            target = checked_target(spec, setup)
        sheet = make_sheet(target, spec, setup, args.paper)
    except (SessionError, DoesNotFit) as exc:
        print(f"spotcal target: {exc}", file=sys.stderr)
        return EXIT_REFUSED
    stem = args.out.with_suffix("") if args.out.suffix.lower() in (".pdf", ".svg") else args.out
    for path in write_sheet(sheet, stem):
        print(path)
    print(f"{sheet.paper} {'portrait' if sheet.size_mm[0] < sheet.size_mm[1] else 'landscape'}: print at 100 %")
    return 0
