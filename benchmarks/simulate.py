"""Simulator goals of issue 2: the lab session renders in <= 20 s on one core, and all the demo
sessions of config/demo.yaml take <= 400 MB on disk (200 MB before issue 13 put the thesis
camera's colour noise into the default lab session).

    .venv/bin/python benchmarks/simulate.py [--out benchmarks/out/simulate]

Prints measured numbers and their ratios to the goals (ratio < 1 meets the goal), and one sha256
over every file rendered (names and bytes): the same for two versions of the simulator that give
the same sessions, as a change meant only to be faster must.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # before numpy is imported: one core means one thread everywhere

import argparse  # noqa: E402
import hashlib  # noqa: E402
import shutil  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import yaml  # noqa: E402

from spotcal.sim import simulate_session  # noqa: E402

LAB_GOAL_S = 20.0
DISK_GOAL_MB = 400.0
ROOT = Path(__file__).resolve().parents[1]


def folder_mb(folder: Path) -> float:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file()) / 1e6


def digest(folder: Path) -> str:
    """sha256 over the relative names and bytes of every file under ``folder``, in name order."""
    total = hashlib.sha256()
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        total.update(path.relative_to(folder).as_posix().encode() + b"\0" + hashlib.sha256(path.read_bytes()).digest())
    return total.hexdigest()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "out" / "simulate")
    args = parser.parse_args()
    cv2.setNumThreads(1)
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    sessions = yaml.safe_load((ROOT / "config" / "demo.yaml").read_text())["simulated_sessions"]
    shutil.rmtree(args.out, ignore_errors=True)
    sizes = {}
    for name, spec in sessions.items():
        spec = dict(spec)
        wall, cpu = time.perf_counter(), time.process_time()
        folder = simulate_session(args.out / name, spec.pop("scenario"), spec.pop("seed", 0), **spec)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        sizes[name] = folder_mb(folder)
        frames = len(list((folder / "frames").glob("*.png")))
        print(f"{name:12s} {frames:4d} frames  {sizes[name]:7.1f} MB  {wall:6.2f} s wall  {cpu:6.2f} s cpu (one core)")
        if name == "lab":
            lab = (wall, cpu)
    total = sum(sizes.values())
    print(
        f"lab render, one core: {lab[0]:.2f} s wall, {lab[1]:.2f} s cpu; ratio to the {LAB_GOAL_S:.0f} s goal: "
        f"{lab[0] / LAB_GOAL_S:.2f} (wall), {lab[1] / LAB_GOAL_S:.2f} (cpu)"
    )
    print(
        f"default sessions on disk: {total:.1f} MB; ratio to the {DISK_GOAL_MB:.0f} MB goal: {total / DISK_GOAL_MB:.2f}"
    )
    print(f"sha256 of every file rendered: {digest(args.out)}")
    # wall time on one pinned core counts other processes' time slices too; cpu time does not
    print(f"load average during the run: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
