"""The engine on four-dot sessions: what its centroid-to-centre move and its choice of method do.

For each session folder (with truth.yaml) and its frames.csv: points.csv is built in memory as the
detect stage writes it (`detect.points.dots_as_points`, with the dots' region areas), read by
`calibrate.points.point_data` and calibrated by `point_pipeline.calibrate_points` with the camera
session.yaml states and the plate's stated mount, as the calibrate stage does. Printed: the
engine's recommended method and paired t, and the true errors (camera_in_base against
truth.yaml: mm, deg) of

  * ``new``: the engine's recommended estimate (centroid-to-centre move from the areas);
  * ``new_ml``: its maximum-likelihood fit (what it recommends unless `choose` says otherwise);
  * ``no_move``: the recommended estimate without the areas (no centroid-to-centre move);
  * ``recentred``: the engine run again with the points moved at the first run's ML fit instead
    of at its start (the move recomputed once from a better pose, same radius).

    PYTHONPATH=src .venv/bin/python benchmarks/engine_dots.py demo/raw/lab --frames demo/results/lab/frames.csv
    PYTHONPATH=src .venv/bin/python benchmarks/engine_dots.py --seeds 10 --first-seed 1

With ``--seeds`` each seed's lab session is rendered (`spotcal simulate --scenario lab`, the
simulator's defaults and ``--simulate-args``, e.g. "--chroma-noise-sigma 4" as the demo's lab, or
"--plate-offset-m 0.003" for a mount to estimate) and detected (`spotcal detect`) in a temporary
folder first. What it measured against the retired four-dot pipeline: docs/history/calibration.md.
"""

from __future__ import annotations

import argparse
import shlex
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from spotcal.calibrate.observations import first_effector_per_pose
from spotcal.calibrate.point_pipeline import RECOMMENDED, calibrate_points
from spotcal.calibrate.points import point_data, unseen_poses
from spotcal.calibrate.refine import centred_on_discs
from spotcal.detect.points import dots_as_points
from spotcal.session.load import load_session
from spotcal.session.truth import load_truth

VARIANTS = ["new", "new_ml", "no_move", "recentred"]


def errors(estimate, truth) -> tuple[float, float]:
    """(mm, deg) of a camera_in_base against the true one."""
    dt, da = estimate.distance_to(truth.camera_in_base)
    return dt * 1e3, da


def engine(session, data, **options):
    plate = session.plate
    return calibrate_points(
        session.name,
        data,
        session.camera,
        mount=plate.in_effector,
        mount_known=plate.in_effector_known,
        dropped=unseen_poses(first_effector_per_pose(session), data),
        bootstrap_samples=0,
        **options,
    )


def compare(folder: Path, frames_csv: Path) -> dict:
    session, truth = load_session(folder), load_truth(folder)
    frames = pd.read_csv(frames_csv, skipinitialspace=True)
    frames["status"] = frames["status"].astype(str).str.strip()
    effector = first_effector_per_pose(session)
    data = point_data(dots_as_points(frames), effector, session.target.points_m, session.setup, frames_csv, "plate")

    started = time.perf_counter()
    new = engine(session, data)
    new_s = time.perf_counter() - started
    no_move = engine(session, replace(data, areas_px=None))
    # once more, the move made at the first run's ML fit (the poses it kept and rejected alike)
    ml = new.estimates[RECOMMENDED]
    moved, _ = centred_on_discs(data, session.camera, ml.sensor, ml.mount, new.disc_radius_m)
    moved = replace(moved, areas_px=None)
    recentred = engine(session, moved)
    row = {
        "session": str(folder),
        "method": new.method,
        "paired_t": new.choice["paired_t"],
        "radius_mm": new.disc_radius_m * 1e3,
        "rejected": len(new.rejected),
        "seconds": new_s,
    }
    found = {
        "new": new.recommended.sensor,
        "new_ml": ml.sensor,
        "no_move": no_move.recommended.sensor,
        "recentred": recentred.recommended.sensor,
    }
    for name, sensor in found.items():
        row[f"{name}_mm"], row[f"{name}_deg"] = errors(sensor, truth)
    return row


def rendered(tmp: Path, seed: int, options: list[str]) -> tuple[Path, Path]:
    from spotcal.cli import main

    raw = tmp / f"lab_seed{seed}"
    assert main(["simulate", str(raw), "--scenario", "lab", "--seed", str(seed), *options]) == 0
    assert main(["detect", str(raw), "--results-dir", str(tmp / "results"), "--no-figures"]) == 0
    return raw, tmp / "results" / raw.name / "frames.csv"


def report(rows: list[dict]) -> None:
    table = pd.DataFrame(rows)
    columns = ["method", "paired_t", *(f"{v}_{u}" for v in VARIANTS for u in ("mm", "deg"))]
    with pd.option_context("display.width", 250, "display.max_columns", 40, "display.float_format", "{:.4f}".format):
        print(table.set_index("session")[[*columns, "radius_mm", "rejected"]])
        if len(table) > 1:
            print("\nmedians:")
            print(table[columns[2:]].median().to_frame().T.to_string(index=False))
            print(
                f"\nengine recommends reprojection_ls on {int((table['method'] != RECOMMENDED).sum())} of {len(table)}"
            )
            ratio = table["no_move_mm"] / table["new_mm"]
            print(f"no_move / new translation error: median {ratio.median():.3f}, worst {ratio.max():.3f}")
        print(f"\nseconds per session: {table['seconds'].mean():.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder", nargs="?", type=Path, help="a four-dot session folder with truth.yaml")
    parser.add_argument("--frames", type=Path, help="its frames.csv")
    parser.add_argument("--seeds", type=int, default=0, help="render and detect this many lab seeds instead")
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--simulate-args", default="", help="more options of spotcal simulate, one string")
    args = parser.parse_args()
    rows = []
    if args.folder is not None:
        rows.append(compare(args.folder, args.frames))
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            raw, frames_csv = rendered(Path(tmp), seed, shlex.split(args.simulate_args))
            rows.append(compare(raw, frames_csv) | {"session": f"seed {seed}"})
            print(f"seed {seed}: " + ", ".join(f"{k} {rows[-1][k]:.4f}" for k in ("new_mm", "new_ml_mm", "no_move_mm")))
    np.set_printoptions(precision=4)
    report(rows)


if __name__ == "__main__":
    main()
