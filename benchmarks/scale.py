"""Cost that scales (issue 26): each stage's time and peak memory against the number of poses and
of pixels, with the fitted exponent.

Twin chessboard sessions (`spotcal simulate --scenario chessboard --setup eye_in_hand
--no-camera-in-session`: the camera on the arm and estimated from the views, as kuka2_eyeinhand's)
along two lines through the grid: ``--poses`` (10, 30, 100, 300) at ``--base-megapixels`` (1), and
``--megapixels`` (1, 2, 8: 1152 x 864, 1632 x 1224, 3264 x 2448) at ``--base-poses`` (30); one
frame a pose. Each stage runs as its workflow job would, alone in a fresh Python (its imports
before the clock starts; OpenCV on the job's threads, the linear algebra on one, as the job server
sets them): detect on ``--threads`` (2), intrinsics and calibrate (its leave-one-pose-out
validation and the workflow's 200 bootstrap resamples) on one; figures left out. Printed per
session and stage: wall and CPU seconds and the child's peak resident memory (MB, imports
included: see the 10-pose row), then per stage the exponent b of time ~ a n^b fitted by least
squares in log-log over each line (n: poses, or pixels per image), and between its two largest
sizes (where the fixed costs count least). Goals, on the CPU exponents (wall time on a shared
machine follows its load): detection linear in images x pixels (b <= 1.1 along both lines),
calibration no worse than quadratic in poses, and the 300-pose session's three stages under 5
minutes (wall) on 2 cores.

    .venv/bin/python benchmarks/scale.py                          # both lines (the 8 Mpx render is slow)
    .venv/bin/python benchmarks/scale.py --poses 10 30 100 --megapixels 1 2 --keep /tmp/scale

Sessions are rendered into a temporary (or the ``--keep``) folder first (not timed; kept sessions
are reused). Exits 1 when a goal is missed on what was run.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
STAGES = ("detect", "intrinsics", "calibrate")
ONE_THREAD = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "GOTO_NUM_THREADS")
SEED = 26
GOAL_DETECT_EXPONENT, GOAL_CALIBRATE_EXPONENT, GOAL_SESSION_S = 1.1, 2.0, 300.0


def render(raw: Path, poses: int, megapixels: float, threads: int) -> Path:
    folder = raw / f"chessboard_{poses}poses_{megapixels:g}mpx"
    if not (folder / "session.yaml").exists():
        command = [str(Path(sys.executable).with_name("spotcal")), "simulate", str(folder), "--scenario", "chessboard"]
        options = ["--seed", str(SEED), "--setup", "eye_in_hand", "--no-camera-in-session"]
        sizes = ["--poses", str(poses), "--megapixels", str(megapixels)]
        subprocess.run([*command, *options, *sizes], check=True, capture_output=True, env=_env(threads))
    return folder


def _env(threads: int) -> dict:
    env = {**os.environ, **dict.fromkeys(ONE_THREAD, "1")}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT / "src"), env.get("PYTHONPATH")]))
    return env


def run_stage(stage: str, session: Path, out: Path, threads: int) -> dict:
    """``stage`` in a child Python (``--stage``): its wall and CPU seconds as it reports them, and
    its peak resident memory (the child's rusage)."""
    command = [sys.executable, __file__, "--stage", stage, str(session), str(out), str(threads)]
    child = subprocess.Popen(command, stdout=subprocess.PIPE, env=_env(threads), text=True)
    output = child.stdout.read()
    _, status, usage = os.wait4(child.pid, 0)
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode:
        sys.exit(f"{stage} of {session.name} failed ({child.returncode})")
    return {**json.loads(output.strip().splitlines()[-1]), "peak_mb": usage.ru_maxrss / 1024}


def _stage_in_child(stage: str, session: Path, out: Path, threads: int) -> None:
    import cv2

    from spotcal.calibrate.stage import calibrate
    from spotcal.detect.stage import detect
    from spotcal.intrinsics.stage import estimate_intrinsics
    from spotcal.paths import rule_files

    cv2.setNumThreads(threads)  # as the job server does for a job of that many threads
    files = {**rule_files(stage, session, out), "figures": None}
    calls = {
        "detect": lambda: detect(**files, threads=threads),
        "intrinsics": lambda: estimate_intrinsics(**files),
        "calibrate": lambda: calibrate(**files, camera=[out / "camera.json"]),
    }
    wall, cpu = time.perf_counter(), time.process_time()
    calls[stage]()
    print(json.dumps({"wall_s": time.perf_counter() - wall, "cpu_s": time.process_time() - cpu}))


def exponent(n, seconds, last: bool = False) -> float:
    """b of seconds ~ a n^b, least squares in log-log over every size (``last``: between the two
    largest only, where the fixed costs matter least); NaN with fewer than two sizes."""
    order = np.argsort(np.asarray(n, float))
    n, seconds = np.asarray(n, float)[order], np.asarray(seconds, float)[order]
    if len(np.unique(n)) < 2:
        return float("nan")
    if last:
        n, seconds = n[-2:], seconds[-2:]
    return float(np.polyfit(np.log(n), np.log(seconds), 1)[0])


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] == "--stage":
        stage, session, out, threads = sys.argv[2:6]
        _stage_in_child(stage, Path(session), Path(out), int(threads))
        return 0
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--poses", type=int, nargs="+", default=[10, 30, 100, 300])
    parser.add_argument("--megapixels", type=float, nargs="+", default=[1, 2, 8])
    parser.add_argument("--base-poses", type=int, default=30, help="the poses of the pixels line")
    parser.add_argument("--base-megapixels", type=float, default=1, help="the image size of the poses line")
    parser.add_argument("--threads", type=int, default=2, help="the detect job's threads (the others: one)")
    parser.add_argument("--keep", type=Path, help="render the sessions and write their results here (kept)")
    args = parser.parse_args()
    grid = sorted(
        {(p, args.base_megapixels) for p in args.poses} | {(args.base_poses, m) for m in args.megapixels},
        key=lambda pm: (pm[1], pm[0]),
    )
    with tempfile.TemporaryDirectory(prefix="spotcal-scale-") as tmp:
        work = args.keep or Path(tmp)
        rows = []
        for poses, megapixels in grid:
            session = render(work / "raw", poses, megapixels, args.threads)
            out = work / "results" / session.name
            out.mkdir(parents=True, exist_ok=True)
            pixels = _pixels(session)
            for stage in STAGES:
                measured = run_stage(stage, session, out, args.threads)
                rows.append({"poses": poses, "pixels": pixels, "stage": stage, **measured})
                print(_line(rows[-1]), flush=True)
    table = pd.DataFrame(rows)
    print("\n" + table.to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    return _verdict(table, args)


def _pixels(session: Path) -> int:
    import yaml

    truth = yaml.safe_load((session / "truth.yaml").read_text())
    return int(truth["camera"]["width"]) * int(truth["camera"]["height"])


def _line(row: dict) -> str:
    return (
        f"{row['poses']:4d} poses {row['pixels'] / 1e6:4.1f} Mpx {row['stage']:10s} "
        f"{row['wall_s']:8.2f} s wall {row['cpu_s']:8.2f} s CPU {row['peak_mb']:7.0f} MB"
    )


def _verdict(table: pd.DataFrame, args) -> int:
    along_poses = table[table["pixels"] == _pixels_of(table, args.base_megapixels)]
    along_pixels = table[table["poses"] == args.base_poses]
    print("\nfitted exponent b of time ~ n^b, wall (CPU); over every size, and between the two largest")
    met = True
    for stage in STAGES:
        p, x = along_poses[along_poses["stage"] == stage], along_pixels[along_pixels["stage"] == stage]
        fits = {
            (line, last): (exponent(rows[key], rows["wall_s"], last), exponent(rows[key], rows["cpu_s"], last))
            for line, rows, key in (("poses", p, "poses"), ("pixels", x, "pixels"))
            for last in (False, True)
        }
        print(
            f"  {stage:10s}"
            + "".join(f"  {line}{' last' if last else ''} {w:5.2f} ({c:4.2f})" for (line, last), (w, c) in fits.items())
        )
        worst = {line: max(fits[line, False][1], fits[line, True][1]) for line in ("poses", "pixels")}  # CPU
        if stage == "detect":
            met &= not max(worst.values()) > GOAL_DETECT_EXPONENT
        if stage == "calibrate":
            met &= not worst["poses"] > GOAL_CALIBRATE_EXPONENT
    sessions = table.groupby(["poses", "pixels"])["wall_s"].sum()
    largest = sessions.index.get_level_values("poses").max()
    slowest = float(sessions.xs(largest, level="poses").max())
    if largest >= 300:
        met &= slowest <= GOAL_SESSION_S
    print(
        f"the {largest}-pose session's three stages: {slowest:.1f} s wall (goal at 300 poses: {GOAL_SESSION_S:.0f} s)"
    )
    print("goals met" if met else "a goal is MISSED")
    return 0 if met else 1


def _pixels_of(table: pd.DataFrame, megapixels: float) -> int:
    """The image size (pixels) nearest to ``megapixels`` among those run."""
    sizes = table["pixels"].unique()
    return int(sizes[np.argmin(np.abs(sizes - megapixels * 1e6))])


if __name__ == "__main__":
    sys.exit(main())
