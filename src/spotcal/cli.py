"""The `spotcal` console command: ``spotcal <stage> SESSION [--results-dir DIR]``, one sub-command
per stage, each with its own arguments in ``spotcal/<stage>/cli.py``; ``spotcal import`` and
``spotcal import-bag`` make a new session folder SESSION (``spotcal/session/import_cli.py``, ``bag_cli.py``);
``spotcal target OUT`` a printable target (``spotcal/target/cli.py``); ``spotcal correct-pose FILE`` one
arm reading corrected by a calibration's arm model (``spotcal/export/correct_cli.py``)."""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

# sub-command -> (module with `add_arguments(parser)` and `run(args) -> int`, help, reads and writes results)
COMMANDS = {
    "simulate": ("spotcal.sim.cli", "render a simulated session with ground truth into the folder SESSION", False),
    "detect": ("spotcal.detect.cli", "find the numbered dots or board points in every frame of a session", True),
    "intrinsics": (
        "spotcal.intrinsics.cli",
        "camera.json: the session's camera, or one estimated from its views",
        True,
    ),
    "calibrate": ("spotcal.calibrate.cli", "the camera's pose from a detected session, any target", True),
    "thesis": (
        "spotcal.thesis.cli",
        "the thesis's analysis of a four-dot session: dot positions (§3.2), methods 1-3, Table 1-2",
        True,
    ),
    "plan": ("spotcal.plan.cli", "propose the next arm poses and say when to stop", True),
    "import": ("spotcal.session.import_cli", "a new session SESSION from a robot's pose file and images", False),
    "import-bag": (
        "spotcal.session.bag_cli",
        "a new session SESSION from a ROS 2 bag (images, camera_info, tf)",
        False,
    ),
    "target": ("spotcal.target.cli", "OUT.pdf and OUT.svg: a target to print at exact scale", False),
    "correct-pose": (
        "spotcal.export.correct_cli",
        "one arm reading (effector_in_base) corrected by a calibration's export/arm_correction.yaml",
        False,
    ),
}
# sub-commands that read no session folder: they name their own positional arguments
NO_SESSION = {"target", "correct-pose"}


def parse(argv: list[str]) -> tuple[argparse.Namespace, object]:
    """The arguments of ``spotcal ARGV`` and the sub-command's module (argparse exits on bad ones)."""
    parser = argparse.ArgumentParser(prog="spotcal", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    wanted = argv[0] if argv and argv[0] in COMMANDS else None
    modules = {}
    for name, (module_name, help_text, results) in COMMANDS.items():
        sp = sub.add_parser(name, help=help_text, description=help_text)
        if name not in NO_SESSION:
            sp.add_argument("session", type=Path, metavar="SESSION", help="the session folder (data/raw/<name>)")
        if results:
            sp.add_argument(
                "--results-dir",
                type=Path,
                default=Path("results"),
                help="results root: the session's results are DIR/<name>/ (default: results)",
            )
        # import only the module asked for: each stage pulls in heavy libraries of its own
        if name == wanted:
            modules[name] = importlib.import_module(module_name)
            modules[name].add_arguments(sp)
    args = parser.parse_args(argv)
    if COMMANDS[args.command][2]:  # the session's own results folder, named as the workflow names it
        args.results = args.results_dir / args.session.absolute().name
    return args, modules[args.command]


def main(argv: list[str] | None = None) -> int:
    args, module = parse(sys.argv[1:] if argv is None else argv)
    return int(module.run(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
