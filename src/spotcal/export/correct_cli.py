"""``spotcal correct-pose FILE --pose X Y Z R...``: one reading of the arm, ``effector_in_base``
(the effector's pose in the robot's base frame), corrected by the arm model of a calibration's
export/arm_correction.yaml (`spotcal.export.correction`), printed in the units and rotation
convention it was given in."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ..core.errors import EXIT_BAD_INPUT, SessionError
from ..core.io import read_yaml
from ..core.rotations import CONVENTIONS, columns, from_matrices, to_matrices
from ..session.controller import UNITS_M
from .correction import correct_reading


def add_arguments(parser) -> None:
    parser.add_argument("file", type=Path, metavar="FILE", help="a calibration's export/arm_correction.yaml")
    parser.add_argument(
        "--pose", type=float, nargs="+", required=True, metavar="V", help="x y z, then the rotation's numbers"
    )
    parser.add_argument("--units", choices=sorted(UNITS_M), default="m", help="of x y z (default m)")
    parser.add_argument(
        "--rotation", choices=sorted(CONVENTIONS), default="quat-xyzw", help="its convention (default quat-xyzw)"
    )


def corrected_pose(correction: dict, numbers, units: str, convention: str) -> np.ndarray:
    """x, y, z (``units``) and the rotation's numbers (``convention``) of a reading, corrected."""
    numbers = np.asarray(numbers, float)
    reading = np.eye(4)
    reading[:3, :3] = to_matrices(numbers[3:], convention)[0]
    reading[:3, 3] = numbers[:3] * UNITS_M[units]
    out = correct_reading(correction, reading)
    return np.concatenate([out[:3, 3] / UNITS_M[units], from_matrices(out[:3, :3], convention)[0]])


def run(args) -> int:
    try:
        correction = read_yaml(args.file)
        if not isinstance(correction, dict) or "model" not in correction:
            raise SessionError(args.file, "not an arm_correction.yaml (no 'model'): give a calibration's export file")
        expected = 3 + len(columns(args.rotation))
        if len(args.pose) != expected:
            raise ValueError(f"--pose needs {expected} numbers (x y z {' '.join(columns(args.rotation))})")
        found = corrected_pose(correction, args.pose, args.units, args.rotation)
    except (SessionError, ValueError) as exc:
        print(f"spotcal correct-pose: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    names = " ".join(["x", "y", "z", *columns(args.rotation)])
    print(
        f"# effector_in_base (the effector's pose in the robot's base frame) corrected by the "
        f"{correction['model']} arm model of session {correction.get('session')}: {names}; x y z in {args.units}"
    )
    print(" ".join(format(v, ".9g") for v in found))
    return 0
