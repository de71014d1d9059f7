"""spotcal on two real rigs of other labs (../shared/real, README there), through the workflow as a
user runs it: each dataset is turned into a spotcal-session/2 folder, then
``snakemake --config raw_dir=... simulate=false`` analyses them, and the table below is printed
with the issue's goals (issue 13):

* jin2023_eyetobase (eye-to-hand, 51 poses, ChArUco corners already detected: pixels and 3-D
  points): leave-one-pose-out ≤ 0.91 px median, ≤ 2.26 px p95;
* kuka2_eyeinhand (eye-in-hand, 28 images of a 17 x 24-corner chessboard, no intrinsics): all 28
  views detected with one numbering, intrinsics RMS ≤ 0.1 px, leave-one-pose-out ≤ 1.0 px median,
  ≤ 2.3 px p95;

and issue 25's, with the arm error model the leave-one-pose-out test chose (calibration.json
``arm_model``): kuka2 ≤ 0.80 px median, ≤ 1.70 px p95; jin2023 no worse than before (≤ 0.884 /
2.260 px); on both the share of held-out points inside the predicted 68 % region in 0.55-0.80
or a warning that names why not. Printed: each session's arm model with its LOO with and without,
the paired t of every model tried, the target scale, the coverage and the warnings; then issue
26's speed table (`real_speed`): per session and stage the jobs' wall and CPU seconds from their
benchmark files beside bare OpenCV/scipy baselines run in this process, the ratios and goals
(detect <= 1.3x, calibrate <= 1.0x, kuka2's fresh run <= 1.3x the whole baseline).

    .venv/bin/python benchmarks/real.py [--real ../shared/real] [--keep DIR]   # --real: default shared/real above

The datasets are not copied into the repository; the session folders are made in a temporary (or
the ``--keep``) folder. Exits 1 when a goal is missed, 2 when the data is absent.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from detect_real import real_folder
from real_speed import speed_rows
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
# dataset -> (leave-one-pose-out px median, p95) goals of issue 13
GOALS_PX = {"jin2023_eyetobase": (0.884, 2.260), "kuka2_eyeinhand": (0.80, 1.70)}  # issue 25 (13: 0.91/2.26, 1.0/2.3)
COVERAGE_GOAL = (0.55, 0.80)  # the share of held-out points in the predicted 68 % region (or a warning saying why not)
INTRINSICS_RMS_GOAL_PX = 0.1
# jin2023: the intrinsics the 3-D points imply (SOURCE.md: they lie on a pinhole's rays to 1e-4 px);
# the pixels are undistorted. Its image size is not shipped: a size that holds every pixel used.
JIN_CAMERA = {
    "width": 1400,
    "height": 1100,
    "fx": 2408.251,
    "fy": 2407.885,
    "cx": 687.243,
    "cy": 562.714,
    "dist": [0.0, 0.0, 0.0, 0.0, 0.0],
}
JIN_PITCH_M = 0.030  # corner k at (30 (k mod 6), 30 (k div 6), 0) mm (SOURCE.md)
JIN_URDF = "jaka_zu7.urdf"  # the Zu7's nominal kinematics; joint.txt's readings through it are tcpEx.txt to 0.14 mm


def _pose_columns(effector_in_base) -> dict:
    quat = Rotation.from_matrix(effector_in_base[:3, :3]).as_quat()
    return {**dict(zip("xyz", effector_in_base[:3, 3])), **dict(zip(("qx", "qy", "qz", "qw"), quat))}


def _write_session(folder: Path, doc: dict, poses: list[dict]) -> Path:
    pd.DataFrame(poses).to_csv(folder / "poses.csv", index=False)
    (folder / "session.yaml").write_text(yaml.safe_dump({"format": "spotcal-session/2", **doc}, sort_keys=False))
    return folder


def kuka2_session(source: Path, folder: Path) -> Path:
    """kuka2_eyeinhand as a spotcal-session/2 folder: line NN of RobotPosesVec.txt (row-major 4x4
    effector_in_base, metres) with frame_NN.png (copied: a session names only its own files); the
    17 x 24-corner 15 mm chessboard fixed in the base; no camera (estimated from the views)."""
    (folder / "frames").mkdir(parents=True)
    poses = []
    lines = [line for line in (source / "RobotPosesVec.txt").read_text().splitlines() if line.strip()]
    for i, line in enumerate(lines):
        name = f"frames/frame_{i + 1:02d}.png"
        (folder / name).write_bytes((source / f"frame_{i + 1:02d}.png").read_bytes())
        poses.append(
            {"frame": i, "pose": i, "file": name, **_pose_columns(np.array(line.split(), float).reshape(4, 4))}
        )
    target = {"type": "chessboard", "pattern": [17, 24], "square": 0.015}
    return _write_session(folder, {"kind": "calibration", "setup": "eye_in_hand", "target": target}, poses)


def _jin2023_reading(tcp_row) -> dict:
    """poses.csv's x..qw of a tcpEx.txt row (mm, roll-pitch-yaw rad = scipy "xyz", effector_in_base)."""
    x, y, z, roll, pitch, yaw = tcp_row
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix()
    pose[:3, 3] = np.array([x, y, z]) / 1e3
    return _pose_columns(pose)


def jin2023_session(source: Path, folder: Path, joints: bool = False) -> Path:
    """jin2023_eyetobase as a spotcal-session/2 folder of observations (no images): row i of
    tcpEx.txt (`_jin2023_reading`), or with ``joints`` row i of joint.txt (rad) and the Jaka Zu7's
    nominal URDF (copied into the session: its link ``tcp``), with pointUndistort/<i>, its 24
    corners' undistorted pixels and camera-frame 3-D points (mm); the board's 24 corners as target
    points on its stated 30 mm grid, its mount on the effector unknown."""
    folder.mkdir(parents=True)
    tcp = np.loadtxt(source / "robot" / "tcpEx.txt")
    angles = np.loadtxt(source / "robot" / "joint.txt")
    poses, observations = [], []
    for i, row in enumerate(tcp):
        reading = {f"q{j + 1}": q for j, q in enumerate(angles[i])} if joints else _jin2023_reading(row)
        poses.append({"frame": i, "pose": i, "file": "", **reading})
        lines = (source / "pointUndistort" / f"{i + 1}_undistort.txt").read_text().split("\n")
        rows = [line.split() for line in lines if line.strip()]
        for xyz, uv in zip(rows[0::2], rows[1::2]):
            observations.append(
                {
                    "frame": i,
                    "point": int(xyz[0]),
                    "u": float(uv[1]),
                    "v": float(uv[2]),
                    **{a: float(c) / 1e3 for a, c in zip("xyz", xyz[1:4])},
                }
            )
    pd.DataFrame(observations).to_csv(folder / "observations.csv", index=False)
    k = np.arange(24)
    grid = pd.DataFrame({"point": k, "x": JIN_PITCH_M * (k % 6), "y": JIN_PITCH_M * (k // 6), "z": 0.0})
    grid.to_csv(folder / "target_points.csv", index=False)
    target = {"type": "points", "points": "target_points.csv", "mount_known": False}
    doc = {
        "kind": "calibration",
        "setup": "eye_to_hand",
        "camera": JIN_CAMERA,
        "target": target,
        "observations": "observations.csv",
    }
    if joints:
        (folder / JIN_URDF).write_bytes((source / "robot" / JIN_URDF).read_bytes())
        doc["robot"] = {"urdf": JIN_URDF, "frame": "tcp"}
    return _write_session(folder, doc, poses)


BUILDERS = {"jin2023_eyetobase": jin2023_session, "kuka2_eyeinhand": kuka2_session}


def absent(real: Path) -> bool:
    """Whether a dataset is missing from ``real`` (said so on stdout)."""
    missing = [name for name in BUILDERS if not (real / name).is_dir()]
    if missing:
        print(f"skipped: {', '.join(missing)} not in {real} (the real datasets are not part of the project)")
    return bool(missing)


def make_sessions(real: Path, work: Path) -> None:
    """Each dataset as a session under ``work``/raw, unless already there."""
    for name, build in BUILDERS.items():
        if not (work / "raw" / name).exists():
            build(real / name, work / "raw" / name)


def run_workflow(work: Path) -> None:
    config = [
        f"raw_dir={work / 'raw'}",
        f"results_dir={work / 'results'}",
        f"logs_dir={work / 'logs'}",
        "simulate=false",
        "plan={study: false}",
    ]
    done = subprocess.run([SNAKEMAKE, "--cores", "2", "--config", *config], cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"snakemake failed ({done.returncode}):\n{done.stderr[-3000:]}")


def summary(results: Path, name: str) -> dict:
    calibration = json.loads((results / "calibration.json").read_text())
    camera = json.loads((results / "camera.json").read_text())
    frames = pd.read_csv(results / "frames.csv")
    loo = calibration["validation"]
    median_goal, p95_goal = GOALS_PX[name]
    met = loo["loo_px_median"] <= median_goal and loo["loo_px_p95"] <= p95_goal
    if camera["source"] == "estimated":
        met = met and camera["rms_px"] <= INTRINSICS_RMS_GOAL_PX and (frames["status"] == "ok").all()
    share = loo["coverage_68"]["share_reported"]
    low, high = COVERAGE_GOAL
    met = met and (low <= share <= high or any("1σ" in w for w in calibration["warnings"]))
    arm = calibration["arm_model"]
    return {
        "dataset": name,
        "setup": calibration["setup"],
        "views ok": f"{int((frames['status'] == 'ok').sum())} of {len(frames)}",
        "camera": camera["source"],
        "intrinsics RMS px": camera["rms_px"],
        "recommended": calibration["method"],
        "LOO px median": loo["loo_px_median"],
        "LOO px p95": loo["loo_px_p95"],
        "LOO mm median": loo["loo_mm_median"],
        "LOO mm p95": loo["loo_mm_p95"],
        "arm model": arm["name"],
        "plain px median": arm["loo_without"]["loo_px_median"],
        "plain px p95": arm["loo_without"]["loo_px_p95"],
        "in 68 %": share,
        "goal px": f"<= {median_goal} / {p95_goal}",
        "met": "yes" if met else "NO",
        "poses rejected": len(calibration["poses_rejected"]),
    }


def methods_table(results: Path) -> pd.DataFrame:
    methods = json.loads((results / "calibration.json").read_text())["methods"]
    rows = [
        {"method": name, **{k: v for k, v in m["validation"].items() if k.startswith("loo")}}
        for name, m in methods.items()
        if "validation" in m
    ]
    return pd.DataFrame(rows).sort_values("loo_px_median")


def arm_table(results: Path) -> tuple[pd.DataFrame, str]:
    """Every arm error model tried (`spotcal.calibrate.arm`): its LOO and paired t; and the rest in words."""
    calibration = json.loads((results / "calibration.json").read_text())
    arm = calibration["arm_model"]
    rows = [
        {"arm model": name, **{k: v for k, v in m.items() if k.startswith("loo") or k in ("against", "paired_t")}}
        for name, m in arm["models"].items()
    ]
    scale, cover = arm.get("target_scale", {}), calibration["validation"]["coverage_68"]
    inflation = calibration["uncertainty"]["inflation"]
    words = [
        f"chosen: {arm['name']} ({arm['what']}); target scale {scale.get('value', float('nan')):.4f} "
        f"± {scale.get('sigma', float('nan')):.4f}",
        f"held-out points inside the predicted 68 % region: {cover['share']:.3f} (95 %: {cover['share_95']:.3f}); "
        f"1σ times {inflation['factor']:.2f}, grown to cover: "
        + (", ".join(c["estimator"] for c in inflation["covering"]) or "none"),
        f"1σ rotation deg {np.round(calibration['uncertainty']['rotation_deg'], 4).tolist()}, "
        f"translation mm {np.round(calibration['uncertainty']['translation_mm'], 3).tolist()}",
        *(f"warning: {w}" for w in calibration["warnings"]),
    ]
    return pd.DataFrame(rows), "\n".join(words)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--real", type=Path, default=real_folder(), help="default: ../shared/real above the checkout")
    parser.add_argument("--keep", type=Path, help="make the sessions and results here (kept)")
    args = parser.parse_args()
    if absent(args.real):
        return 2
    with tempfile.TemporaryDirectory(prefix="spotcal-real-") as tmp:
        work = args.keep or Path(tmp)
        make_sessions(args.real, work)
        run_workflow(work)
        pd.set_option("display.width", 220)
        table = pd.DataFrame([summary(work / "results" / name, name) for name in BUILDERS])
        print(table.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
        for name in BUILDERS:
            print(f"\n{name}: every method's leave-one-pose-out error")
            print(methods_table(work / "results" / name).to_string(index=False, float_format=lambda v: f"{v:.3f}"))
            arms, words = arm_table(work / "results" / name)
            print(f"\n{name}: the arm error models (chosen by leave-one-pose-out, paired t > 2 over the one before)")
            print(arms.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
            print(words)
        speed = speed_rows(work / "raw", work / "results", work / "logs")
    print("\nspeed: each job as its benchmark file logged it in the run above, beside the bare OpenCV/scipy baseline")
    print("run in this process after it (benchmarks/real_speed.py; wall goals, CPU the steadier under load)")
    print(speed.to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    return 0 if (table["met"] == "yes").all() and not (speed["met"] == "NO").any() else 1


if __name__ == "__main__":
    sys.exit(main())
