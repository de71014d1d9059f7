"""``spotcal detect SESSION``: the numbered points in every frame of a session: the four dots
(thesis §3.1) or a board's points (spotcal-session/2; or its observations.csv)."""

from __future__ import annotations

import logging
import os

from ..paths import rule_files
from ..session.outline import outline
from .stage import detect_dots, detect_points


def add_arguments(parser) -> None:
    parser.add_argument("--no-figures", action="store_true", help="write only the tables")
    parser.add_argument("-v", "--verbose", action="store_true", help="log every rejected frame")
    parser.add_argument(
        "--threads", type=int, default=len(os.sched_getaffinity(0)), help="decoding threads (default: every core)"
    )


def _rule(folder) -> str:
    """The detect rule of a session, chosen as the workflow chooses it (from session.yaml alone, not
    a second load of the session); one that does not load goes to detect_dots, whose guard records why."""
    return "detect_points" if outline(folder).points else "detect_dots"


def run(args) -> int:
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO, format="%(name)s: %(message)s")
    out = args.results
    rule = _rule(args.session)
    files = rule_files(rule, args.session, out)
    figures = None if args.no_figures else files["figures"]
    if rule == "detect_dots":
        frames, poses = detect_dots(**{**files, "figures": figures}, threads=args.threads)
        print(
            f"{out / 'frames.csv'}: {int((frames['status'] == 'ok').sum())} of {len(frames)} frames ok, "
            f"{int((poses['status'] == 'ok').sum())} of {len(poses)} poses ok"
        )
    else:
        frames, points = detect_points(**{**files, "figures": figures})
        ok = int((frames["status"] == "ok").sum())
        print(f"{out / 'frames.csv'}: {ok} of {len(frames)} frames ok; {out / 'points.csv'}: {len(points)} points")
    return 0
