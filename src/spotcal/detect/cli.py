"""``spotcal detect SESSION``: the four numbered dots in every frame of a session (thesis §3.1)."""

from __future__ import annotations

import logging
import os

from ..paths import rule_files
from .stage import detect_dots


def add_arguments(parser) -> None:
    parser.add_argument("--no-figures", action="store_true", help="write only frames.csv and detection_poses.csv")
    parser.add_argument("-v", "--verbose", action="store_true", help="log every rejected frame")
    parser.add_argument(
        "--threads", type=int, default=len(os.sched_getaffinity(0)), help="decoding threads (default: every core)"
    )


def run(args) -> int:
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO, format="%(name)s: %(message)s")
    out = args.results
    files = rule_files("detect_dots", args.session, out)
    frames, poses = detect_dots(
        **{**files, "figures": None if args.no_figures else files["figures"]}, threads=args.threads
    )
    print(
        f"{out / 'frames.csv'}: {int((frames['status'] == 'ok').sum())} of {len(frames)} frames ok, "
        f"{int((poses['status'] == 'ok').sum())} of {len(poses)} poses ok"
    )
    return 0
