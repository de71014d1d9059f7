"""Issue 25: on twin board sessions, whose arm has no systematic error, is the plain arm model kept
(goal: on ≥ 90 % of seeds), and does the 1σ bear out (the share of held-out points inside the
predicted 68 % region between 0.55 and 0.80)? Each seed: ``spotcal simulate FOLDER --scenario
charuco --seed N``, then the chain of tests/fixtures/stages.py::calibrate_session.

    PYTHONPATH=src .venv/bin/python benchmarks/arm_twin.py [--seeds 10] [--first-seed 1]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from fixtures.stages import calibrate_session  # noqa: E402


def one(seed: int, work: Path, scenario: str) -> dict:
    folder = work / f"{scenario}_{seed}"
    spotcal = str(Path(sys.executable).with_name("spotcal"))
    subprocess.run([spotcal, "simulate", str(folder), "--scenario", scenario, "--seed", str(seed)], check=True)
    found = calibrate_session(folder, work / "results" / folder.name, bootstrap=0)
    arm, cover = found["arm_model"], found["validation"]["coverage_68"]
    return {
        "seed": seed,
        "method": found["method"],
        "arm model": arm["name"],
        "LOO px median": found["validation"]["loo_px_median"],
        "t target_scale": arm["models"].get("target_scale", {}).get("paired_t"),
        "t affine": arm["models"].get("affine", {}).get("paired_t"),
        "target scale": arm["target_scale"]["value"],
        "coverage 68": cover["share"],
        "after inflation": cover["share_reported"],
        "1σ factor": found["uncertainty"]["inflation"]["factor"],
        "coverage 95": cover["share_95"],
        "warnings": len(found["warnings"]),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--scenario", default="charuco")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="spotcal-arm-") as tmp:
        rows = []
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            rows.append(one(seed, Path(tmp), args.scenario))
            print(pd.DataFrame(rows[-1:]).to_string(index=False, header=len(rows) == 1), flush=True)
    table = pd.DataFrame(rows)
    plain = float((table["arm model"] == "plain").mean())
    inside = float(table["coverage 68"].between(0.55, 0.80).mean())
    after = float(table["after inflation"].between(0.55, 0.80).mean())
    print(f"plain kept on {plain:.0%} of seeds (goal >= 90 %); coverage in 0.55-0.80 on {inside:.0%}")
    print(f"after the 1σ's inflation on {after:.0%}")
    return 0 if plain >= 0.9 else 1


if __name__ == "__main__":
    sys.exit(main())
