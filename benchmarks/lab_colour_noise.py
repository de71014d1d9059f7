"""The default lab session without and with the thesis camera's colour noise (issue 13 item 6):
its size on disk, its detection noise against the truth and its calibration's true error.

    PYTHONPATH=src .venv/bin/python benchmarks/lab_colour_noise.py [--out benchmarks/out/lab_noise] [--seed 2009]

Renders ``lab`` at ``chroma_noise_sigma`` 0 and `THESIS_CHROMA_NOISE_SIGMA`, runs the detect and
calibrate stage functions on each (calibrate with the truth: calibration.json's ``accuracy``),
and prints one line per level.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import pandas as pd

from spotcal.calibrate.stage import calibrate
from spotcal.detect.accuracy import dot_errors_px, read_truth_dots, summary
from spotcal.detect.stage import detect
from spotcal.paths import rule_files
from spotcal.sim import simulate_session
from spotcal.sim.render import THESIS_CHROMA_NOISE_SIGMA

ROOT = Path(__file__).resolve().parents[1]


def folder_mb(folder: Path) -> float:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file()) / 1e6


def measure(out: Path, seed: int, chroma: float) -> dict:
    raw = simulate_session(out / "raw" / "lab", "lab", seed, chroma_noise_sigma=chroma)
    results = out / "results" / "lab"
    detect(**{**rule_files("detect", raw, results), "figures": None})
    calibrate(**{**rule_files("calibrate", raw, results), "figures": None}, truth=[raw / "truth.yaml"])
    frames = pd.read_csv(results / "frames.csv")
    dots = summary(dot_errors_px(frames, read_truth_dots(raw)))
    accuracy = json.loads((results / "calibration.json").read_text())["accuracy"]
    return {"mb": folder_mb(raw), "ok": int((frames["status"] == "ok").sum()), "dots": dots, "accuracy": accuracy}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "out" / "lab_noise")
    parser.add_argument("--seed", type=int, default=2009)
    args = parser.parse_args()
    for chroma in (0.0, THESIS_CHROMA_NOISE_SIGMA):
        out = args.out / f"chroma_{chroma:g}"
        shutil.rmtree(out, ignore_errors=True)
        m = measure(out, args.seed, chroma)
        accuracy = m["accuracy"]
        best = accuracy["methods"][accuracy["method"]]
        print(
            f"chroma_noise_sigma {chroma:g}: {m['mb']:.1f} MB, {m['ok']} frames ok, dot error median "
            f"{m['dots']['median_px']:.4f} px, p95 {m['dots']['p95_px']:.4f} px; {accuracy['method']}: "
            f"{best['translation_error_mm']:.3f} mm, {best['rotation_error_deg']:.4f} deg from the truth; "
            f"error in sigma {accuracy['recommended_error_in_sigma']}; over the bias-free bound "
            f"{accuracy['recommended_over_ideal']}"
        )


if __name__ == "__main__":
    main()
