"""``spotcal detect SESSION``: the numbered points in every frame of a session: the four dots
(thesis §3.1) or a board's points (spotcal-session/2; or its observations.csv)."""

from __future__ import annotations

import logging
import os

from ..paths import rule_files
from .stage import detect


def add_arguments(parser) -> None:
    parser.add_argument("--no-figures", action="store_true", help="write only the tables")
    parser.add_argument("-v", "--verbose", action="store_true", help="log every rejected frame")
    parser.add_argument(
        "--threads", type=int, default=len(os.sched_getaffinity(0)), help="decoding threads (default: every core)"
    )


def run(args) -> int:
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO, format="%(name)s: %(message)s")
    out = args.results
    files = rule_files("detect", args.session, out)
    figures = None if args.no_figures else files["figures"]
    frames, points = detect(**{**files, "figures": figures}, threads=args.threads)
    ok = int((frames["status"] == "ok").sum())
    print(f"{out / 'frames.csv'}: {ok} of {len(frames)} frames ok; {out / 'points.csv'}: {len(points)} points")
    return 0
