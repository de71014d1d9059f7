"""`spotcal detect`: the four numbered dots in every frame of a session (thesis §3.1)."""

from __future__ import annotations

import logging
from pathlib import Path


def add_arguments(parser) -> None:
    parser.add_argument("session", type=Path, help="session folder (docs/session-format.md)")
    parser.add_argument("--results", type=Path, help="output folder (default: results/<session name>)")
    parser.add_argument("--no-figures", action="store_true", help="write only frames.csv and detection_poses.csv")
    parser.add_argument("-v", "--verbose", action="store_true", help="log every rejected frame")


def run(args) -> int:
    from .stage import run_detect

    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO, format="%(name)s: %(message)s")
    out = args.results or Path("results") / args.session.resolve().name
    frames, poses = run_detect(args.session, out, figures=not args.no_figures)
    print(f"{out / 'frames.csv'}: {int((frames['status'] == 'ok').sum())} of {len(frames)} frames ok, "
          f"{int((poses['status'] == 'ok').sum())} of {len(poses)} poses ok")
    return 0
