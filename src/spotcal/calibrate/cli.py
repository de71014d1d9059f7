"""``spotcal calibrate SESSION``: the camera's pose (camera_in_base or camera_in_effector) of a
calibration session of any target, after ``spotcal detect`` (and ``spotcal intrinsics`` for a
target other than the four-dot plate), with the export files and the figures."""

from __future__ import annotations

import os

from ..paths import rule_files
from ..session.outline import outline
from .stage import DEFAULT_BOOTSTRAP, calibrate


def add_arguments(parser) -> None:
    parser.add_argument("--bootstrap", type=int, default=DEFAULT_BOOTSTRAP, help="bootstrap resamples over poses")
    parser.add_argument(
        "--threads", type=int, default=len(os.sched_getaffinity(0)), help="worker processes (default: every core)"
    )


def run(args) -> int:
    raw, out = args.session, args.results
    found = outline(raw)
    camera = [out / "camera.json"] if found.points else []
    truth = [raw / "truth.yaml"] if found.truth else []
    files = rule_files("calibrate", raw, out)
    written = calibrate(**files, camera=camera, truth=truth, bootstrap=args.bootstrap, threads=args.threads)
    for path in written:
        print(path)
    return 0
