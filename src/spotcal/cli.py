"""The `spotcal` console command: one sub-command per stage, each owned by its module."""

from __future__ import annotations

import importlib
import sys

# sub-command -> module with `add_arguments(parser)` and `run(args) -> int`
COMMANDS = {
    "simulate": ("spotcal.sim.cli", "render a simulated session with ground truth"),
    "detect": ("spotcal.detect.cli", "find the four numbered dots in every frame of a session"),
    "localise": ("spotcal.localise_cli", "dot positions in the camera frame (thesis §3.2)"),
    "calibrate": ("spotcal.calibrate_cli", "camera_in_base from a detected session (thesis §4.1)"),
    "plan": ("spotcal.plan_cli", "propose the next arm poses and say when to stop"),
}


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="spotcal", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    argv = sys.argv[1:] if argv is None else argv
    wanted = argv[0] if argv and argv[0] in COMMANDS else None
    modules = {}
    for name, (module_name, help_text) in COMMANDS.items():
        sp = sub.add_parser(name, help=help_text, description=help_text)
        # import only the module asked for: each stage pulls in heavy libraries of its own
        if name == wanted:
            modules[name] = importlib.import_module(module_name)
            modules[name].add_arguments(sp)
    args = parser.parse_args(argv)
    return int(modules[args.command].run(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
