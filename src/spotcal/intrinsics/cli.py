"""``spotcal intrinsics SESSION``: camera.json from the detected points (after ``spotcal detect``)."""

from __future__ import annotations

import logging

from ..paths import rule_files
from .stage import estimate_intrinsics


def add_arguments(parser) -> None:
    parser.add_argument("--no-figures", action="store_true", help="write only camera.json")


def run(args) -> int:
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    out = args.results_dir / args.session.resolve().name
    files = rule_files("intrinsics", args.session, out)
    doc = estimate_intrinsics(**{**files, "figures": None if args.no_figures else files["figures"]})
    sigma = doc["sigma"]
    spread = f", 1 sigma fx {sigma['fx']:.3f} fy {sigma['fy']:.3f} px" if sigma else ""
    fit = "no fit measured (one point a view)" if doc["rms_px"] is None else f"RMS {doc['rms_px']:.4f} px"
    print(f"{out / 'camera.json'}: {doc['source']}, {doc['views']} views, {fit}{spread}")
    return 0
