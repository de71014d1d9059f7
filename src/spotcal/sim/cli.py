"""``spotcal simulate SESSION``: render a simulated session with ground truth into the folder SESSION
(created; old frames replaced; docs/simulator.md)."""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import typing

from .options import Options
from .simulate import SCENARIO_NAMES, simulate_session

_TYPES = {
    "int": int,
    "float": float,
    "str": str,
    "int | None": int,
    "float | None": float,
    "tuple[float, ...] | None": float,
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", required=True, choices=sorted(SCENARIO_NAMES), help="which experiment to render")
    parser.add_argument("--seed", type=int, default=0, help="random seed; the same seed gives byte-identical files")
    hints = typing.get_type_hints(Options)
    for f in dataclasses.fields(Options):
        flag = "--" + f.name.replace("_", "-")
        help_text = f"{f.metadata['help']} (default: {f.default})"
        if hints[f.name] is bool:
            parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=f.default, help=help_text)
        else:
            kind = _TYPES[str(f.type)]
            nargs = f.metadata.get("nargs")
            parser.add_argument(
                flag,
                type=kind,
                default=f.default,
                nargs=nargs,
                metavar=f.metadata.get("metavar", "DEG") if nargs else None,
                help=help_text,
            )


def run(args: argparse.Namespace) -> int:
    options = {f.name: getattr(args, f.name) for f in dataclasses.fields(Options)}
    try:
        folder = simulate_session(args.session, args.scenario, args.seed, os.cpu_count() or 1, **options)
    except (ValueError, RuntimeError) as exc:
        print(f"spotcal simulate: {exc}", file=sys.stderr)
        return 2
    print(folder)
    return 0
