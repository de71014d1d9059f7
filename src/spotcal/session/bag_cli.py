"""``spotcal import-bag SESSION --bag DIR --image-topic T --camera-info-topic C --base-frame B
--effector-frame E``: a new session from a ROS 2 bag (docs/workflow.md, "Importing")."""

from __future__ import annotations

import argparse
import sys

from ..core.errors import EXIT_BAD_INPUT, SessionError
from .import_cli import add_settings_arguments, same_pose
from .importer import BagTopics, import_bag


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--bag", required=True, metavar="DIR", help="the bag folder (with metadata.yaml)")
    parser.add_argument("--image-topic", required=True, help="sensor_msgs/Image or CompressedImage topic")
    parser.add_argument("--camera-info-topic", required=True, help="its sensor_msgs/CameraInfo topic")
    parser.add_argument("--base-frame", required=True, help="tf frame of the robot base, e.g. base_link")
    parser.add_argument("--effector-frame", required=True, help="tf frame the plate is mounted on, e.g. tool0")
    parser.add_argument(
        "--tolerance-s",
        type=float,
        default=0.01,
        help="largest time between an image's stamp and the tf messages used for it (default 0.01)",
    )
    add_settings_arguments(parser)


def run(args) -> int:
    if not args.tolerance_s >= 0:
        print("spotcal import-bag: --tolerance-s must be a time in seconds, 0 or more", file=sys.stderr)
        return 2
    topics = BagTopics(args.image_topic, args.camera_info_topic, args.base_frame, args.effector_frame)
    try:
        report = import_bag(args.session, args.bag, topics, args.tolerance_s, args.settings, same_pose(args))
    except SessionError as exc:
        print(f"spotcal import-bag: bad input: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print("\n".join(report))
    return 0
