"""``spotcal import SESSION --poses FILE --images DIR --units mm|m --rotation CONVENTION``: a new
session from a robot controller's pose file and a folder of images (docs/workflow.md, "Importing")."""

from __future__ import annotations

import argparse
import sys

from ..core.errors import EXIT_BAD_INPUT, SessionError
from .controller import POSE_IS, ROTATIONS, UNITS_M, PoseFormat
from .importer import SamePose, import_poses


def add_settings_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments both importers share: the template settings and what counts as one arm pose."""
    parser.add_argument(
        "--settings",
        metavar="FILE",
        help="a session.yaml whose settings (camera, plate, detection, ...) the session takes; "
        "default: the thesis's four-dot eye-to-hand settings, without a camera",
    )
    same = SamePose()
    parser.add_argument(
        "--same-pose-mm",
        type=float,
        default=same.tolerance_mm,
        help=f"consecutive frames whose readings differ by at most this are one arm pose (default {same.tolerance_mm})",
    )
    parser.add_argument(
        "--same-pose-deg",
        type=float,
        default=same.tolerance_deg,
        help=f"the same in rotation (default {same.tolerance_deg})",
    )


def same_pose(args) -> SamePose:
    return SamePose(args.same_pose_mm, args.same_pose_deg)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--poses", required=True, metavar="FILE", help="the robot poses, one per line")
    parser.add_argument("--images", required=True, metavar="DIR", help="the folder of images (.png, .jpg)")
    parser.add_argument("--units", required=True, choices=sorted(UNITS_M), help="unit of the positions")
    parser.add_argument(
        "--rotation",
        required=True,
        choices=list(ROTATIONS),
        help="how the rotation is written (core/rotations.py); matrix, matrix-colmajor: each line a 4x4 "
        "(16 numbers, or 12 without the last row) row by row or column by column",
    )
    parser.add_argument(
        "--pose-is",
        choices=POSE_IS,
        default=POSE_IS[0],
        help="what each line is: the effector (flange or tool) in the robot base, or the base in the effector",
    )
    parser.add_argument(
        "--columns",
        help="names of the columns of a file without a header, e.g. x,y,z,a,b,c (- for a column to skip; "
        "file: the line's image; pose: lines with the same value are one arm pose)",
    )
    parser.add_argument(
        "--frames-per-pose", type=int, default=1, metavar="N", help="images per line, taken in name order (default 1)"
    )
    add_settings_arguments(parser)


def run(args) -> int:
    columns = tuple(c for c in args.columns.replace(",", " ").split()) if args.columns else None
    fmt = PoseFormat(args.units, args.rotation, args.pose_is, columns)
    if args.frames_per_pose < 1:
        print("spotcal import: --frames-per-pose must be at least 1", file=sys.stderr)
        return 2
    try:
        report = import_poses(
            args.session, args.poses, args.images, fmt, args.frames_per_pose, args.settings, same_pose(args)
        )
    except SessionError as exc:
        print(f"spotcal import: bad input: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print("\n".join(report))
    return 0
