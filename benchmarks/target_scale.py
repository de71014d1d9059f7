"""Issue 29: twin chessboard sessions, both setups, with the square stated 1 %, 3 % and 10 % off:
is the target's scale named in calibration.json's warnings with its factor? Each seed and setup:
``spotcal simulate FOLDER --scenario chessboard --setup SETUP --seed N --poses P``, session.yaml's
square multiplied by each factor, then the chain of tests/fixtures/stages.py::calibrate_session.
Prints, per run, the fitted scale and its 1σ, whether a warning names it, and the camera's error
against the truth (m).

    PYTHONPATH=src .venv/bin/python benchmarks/target_scale.py [--seeds 3] [--poses 12] [--factors 1.01 1.03 1.1]
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from fixtures.stages import calibrate_session  # noqa: E402

SETUPS = ("eye_to_hand", "eye_in_hand")
SENSOR = {"eye_to_hand": "camera_in_base", "eye_in_hand": "camera_in_effector"}


def stated_square(folder: Path, factor: float) -> None:
    """session.yaml's square times ``factor`` (the board as printed is the simulator's)."""
    path = folder / "session.yaml"
    document = yaml.safe_load(path.read_text())
    square = document["target"]["square"]
    path.write_text(path.read_text().replace(f"square: {square}", f"square: {square * factor!r}", 1))


def one(folder: Path, factor: float, setup: str, work: Path) -> dict:
    session = work / f"{folder.name}_{round(factor * 1000)}"
    shutil.copytree(folder, session)
    stated_square(session, factor)
    found = calibrate_session(session, work / "results" / session.name, bootstrap=0)
    truth = yaml.safe_load((folder / "truth.yaml").read_text())
    sensor = SENSOR[setup]
    error_m = np.linalg.norm(np.asarray(found[sensor])[:3, 3] - np.asarray(truth[sensor])[:3, 3])
    scale = found["arm_model"]["target_scale"]
    named = [w for w in found["warnings"] if "than stated" in w]
    return {
        "setup": setup,
        "stated / true": factor,
        "scale": scale["value"],
        "1σ": scale["sigma"],
        "off in σ": abs(scale["value"] * factor - 1) / scale["sigma"] if scale["sigma"] else float("nan"),
        "named": bool(named),
        "camera error mm": error_m * 1e3,
        "arm model": found["arm_model"]["name"],
        "warning": named[0][:90] if named else "",
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--poses", type=int, default=12)
    parser.add_argument("--factors", type=float, nargs="+", default=[1.0, 1.01, 1.03, 1.1])
    parser.add_argument("--setups", nargs="+", default=list(SETUPS))
    args = parser.parse_args()
    spotcal = str(Path(sys.executable).with_name("spotcal"))
    rows = []
    with tempfile.TemporaryDirectory(prefix="spotcal-scale-") as tmp:
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            for setup in args.setups:
                folder = Path(tmp) / f"chessboard_{setup}_{seed}"
                command = [spotcal, "simulate", str(folder), "--scenario", "chessboard", "--setup", setup]
                subprocess.run([*command, "--seed", str(seed), "--poses", str(args.poses)], check=True)
                for factor in args.factors:
                    rows.append({"seed": seed, **one(folder, factor, setup, Path(tmp))})
                    print(pd.DataFrame(rows[-1:]).to_string(index=False, header=len(rows) == 1), flush=True)
    table = pd.DataFrame(rows)
    print()
    print(table.groupby(["setup", "stated / true"])["named"].mean().rename("share named").to_string())
    return 0


if __name__ == "__main__":
    sys.exit(main())
