"""The calibration engine on real rigs, without the front end: ../shared/real/ read directly.

    .venv/bin/python benchmarks/real_engine.py [--real DIR] [--bootstrap N] [--no-kuka]

* jin2023_eyetobase (eye-to-hand, 51 poses, 24 ChArUco corners per view with pixels and 3-D
  points): every method's leave-one-pose-out error (px median, p95; mm median, p95), the
  recommended estimator with and without the 3-D camera's depths.
* kuka2_eyeinhand (eye-in-hand, 28 raw chessboard images, no intrinsics): a private stand-in for
  the front end (cv2.findChessboardCornersSB, the numbering tied to the board through the robot
  poses, cv2.calibrateCamera), then the same table.

Both folders' SOURCE.md give the conventions used here. The data stay in ../shared/real (the
default, or SPOTCAL_REAL, or --real); a missing folder is skipped with a line saying so.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # before numpy is imported: BLAS threads on a shared 2-core machine only contend

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from real_data import REAL, jin2023, kuka2  # noqa: E402

from spotcal.calibrate.point_pipeline import calibrate_points  # noqa: E402


def table(calibration) -> pd.DataFrame:
    rows = []
    for name, held in calibration.held_out.items():
        rows.append(
            {
                "method": name,
                "loo_px_median": np.median(held["error_px"]),
                "loo_px_p95": np.percentile(held["error_px"], 95),
                "loo_mm_median": np.median(held["error_mm"]),
                "loo_mm_p95": np.percentile(held["error_mm"], 95),
                "rms_px": calibration.rms_px[name],
            }
        )
    return pd.DataFrame(rows).sort_values("loo_px_median")


def run(label: str, data, camera, bootstrap: int, depth: bool = False):
    start = time.process_time()
    calibration = calibrate_points(label, data, camera, bootstrap_samples=bootstrap, depth=depth)
    seconds = time.process_time() - start
    print(
        f"\n{label}: {len(data)} poses, {int(data.seen.sum())} points; rejected "
        f"{calibration.rejected}; ML noise levels {calibration.noise.to_dict()}; {seconds:.1f} s CPU"
    )
    print(table(calibration).to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    best, held = calibration.recommended.sensor, calibration.validation
    print(
        f"recommended: {calibration.method} (paired t {calibration.choice['paired_t']:.2f}), leave-one-pose-out "
        f"{np.median(held['error_px']):.4f} px median, {np.percentile(held['error_px'], 95):.4f} px p95; "
        f"{best.name} translation {np.round(best.translation_m * 1e3, 2)} mm; 3-D points scaled by "
        f"{calibration.depth_scale}"
    )
    return calibration


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--real", type=Path, default=REAL)
    parser.add_argument("--bootstrap", type=int, default=50)
    parser.add_argument("--no-kuka", action="store_true")
    args = parser.parse_args()
    jin = args.real / "jin2023_eyetobase"
    if jin.is_dir():
        data, camera = jin2023(jin)
        run("jin2023_eyetobase", data, camera, args.bootstrap)
        run("jin2023_eyetobase, the ML fit with the 3-D camera's depths", data, camera, args.bootstrap, depth=True)
    else:
        print(f"{jin}: absent, skipped")
    kuka = args.real / "kuka2_eyeinhand"
    if kuka.is_dir() and not args.no_kuka:
        data, camera, rms, flipped = kuka2(kuka)
        print(
            f"\nkuka2_eyeinhand: {len(data)} views with all {data.points} corners, {flipped} renumbered; "
            f"intrinsics: calibrateCamera RMS {rms:.3f} px; {camera}"
        )
        run("kuka2_eyeinhand", data, camera, args.bootstrap)
    elif not args.no_kuka:
        print(f"{kuka}: absent, skipped")
    return 0


if __name__ == "__main__":
    sys.exit(main())
