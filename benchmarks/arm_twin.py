"""Issue 25's twin must-shows for the arm error models (`spotcal.calibrate.arm`), ≥ 10 seeds each.
Each session is rendered by ``spotcal simulate`` and calibrated by the chain of
tests/fixtures/stages.py::calibrate_session (bootstrap 0); its truth.yaml gives the true camera.

* ``plain``: twin board sessions whose arm has no systematic error: the plain model kept on ≥ 90 %
  of seeds;
* ``joints``: IRp-6 four-dot sessions (``--scenario lab``; ``joints_charuco``, ``joints_chessboard``:
  the IRp-6 holding a board, 16 poses × 1 frame, many points a view; ``joints_charuco_wide``,
  ``joints_chessboard_wide``: the same with the poses spread wider in joint space, simulator option
  ``pose_spread wide``; ``joints_charuco_in_hand``: the camera on the wrist over a ChArUco board on
  the table, its error that of camera_in_effector) whose reported joints carry offsets of
  0.02-0.1° each (random signs, ``joint_offsets_deg``): the fitted offsets (``joint_offsets``,
  the joints `calibrate.joints.identifiable` allows) within 2σ of the truth on ≥ 90 % of
  components, and the true camera error of the pipeline's answer (whichever model the
  leave-one-pose-out test chose) ≤ 1.2x that of its answer on the same sessions rendered without
  offsets (per seed, and over seeds as the ratio of RMS and the median ratio; the true camera taken
  in the frame the readings define, `reported_camera`, since the first joint's offset (eye-in-hand:
  the last one's) is not fitted);
* ``affine``: board sessions whose readings carry an affine position error of 0.5 % (B's entries
  uniform in ±0.005, ``position_error``): the same two checks for B (``affine``);

and in every study the share of held-out points inside the predicted 68 % region (goal 0.55-0.80,
or a warning naming why not). The sessions are small (few poses and frames) so that a study runs
in minutes; the simulator's own anti-aliasing is kept: at ``supersample`` 2 its per-pose dot
bias, which the joint model's weakly determined directions turn into millimetres of camera error,
made the joint study measure the renderer (docs/history/calibration.md).

    PYTHONPATH=src .venv/bin/python benchmarks/arm_twin.py [--study plain|joints|joints_charuco_wide|...] [--seeds 10]
        [--first-seed 1] [--poses N]
"""

from __future__ import annotations

import argparse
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
from spotcal.core.transforms import Transform  # noqa: E402
from spotcal.session.targets import SENSOR_NAME  # noqa: E402
from spotcal.sim.arm import lab_robot  # noqa: E402

# scenario, simulator options (small sessions), the arm model whose parameters are checked
STUDIES = {
    "plain": ("charuco", {}, None),
    "joints": ("lab", {"poses": 30, "frames": 2}, "joint_offsets"),
    "joints_charuco": ("charuco", {"poses": 16, "frames": 1}, "joint_offsets"),
    "joints_chessboard": ("chessboard", {"poses": 16, "frames": 1}, "joint_offsets"),
    "joints_charuco_wide": ("charuco", {"poses": 16, "frames": 1, "pose_spread": "wide"}, "joint_offsets"),
    "joints_chessboard_wide": ("chessboard", {"poses": 16, "frames": 1, "pose_spread": "wide"}, "joint_offsets"),
    "joints_charuco_in_hand": ("charuco", {"poses": 16, "frames": 1, "setup": "eye_in_hand"}, "joint_offsets"),
    "affine": ("charuco", {"poses": 16, "frames": 1}, "affine"),
}
OFFSETS_DEG = (0.02, 0.1)  # each joint's offset magnitude, uniform
AFFINE = 0.005  # B's entries uniform in ±this (0.5 %)
COVERAGE = (0.55, 0.80)
WITHIN_SIGMA, SHARE_GOAL, ERROR_RATIO_GOAL, PLAIN_GOAL = 2.0, 0.9, 1.2, 0.9


def planted(study: str, seed: int) -> dict:
    """The arm error of ``study``'s session ``seed`` as simulator options (none for ``plain``)."""
    rng = np.random.default_rng([25, seed])
    if STUDIES[study][2] == "joint_offsets":
        return {"joint_offsets_deg": (rng.uniform(*OFFSETS_DEG, 6) * rng.choice([-1, 1], 6)).round(4).tolist()}
    if STUDIES[study][2] == "affine":
        return {"position_error": rng.uniform(-AFFINE, AFFINE, 9).round(5).tolist()}
    return {}


def simulate(folder: Path, scenario: str, seed: int, options: dict) -> Path:
    command = [str(Path(sys.executable).with_name("spotcal")), "simulate", str(folder), "--scenario", scenario]
    command += ["--seed", str(seed)]
    for name, value in options.items():
        command += [f"--{name.replace('_', '-')}", *map(str, np.atleast_1d(value))]
    subprocess.run(command, check=True, capture_output=True)
    return folder


def camera_error(found: dict, truth, sensor: str = SENSOR_NAME["eye_to_hand"]) -> tuple[float, float]:
    """(mm, deg) of ``found`` (a {``sensor``: 4x4} entry, camera_in_base or camera_in_effector) from the true one."""
    child, parent = sensor.split("_in_")
    estimate = Transform.from_matrix(np.asarray(found[sensor]), child, parent)
    distance_m, angle_deg = estimate.distance_to(Transform.from_matrix(np.asarray(truth), child, parent))
    return distance_m * 1e3, angle_deg


def reported_camera(truth: dict, options: dict, setup: str) -> np.ndarray:
    """The true sensor pose in the frame the readings define. Eye-to-hand, a first-joint offset d1
    turns every reading by L = FK(q + d1 e1) FK(q)⁻¹, the same at every q, which no fit can tell
    from the camera's own turn (`calibrate.joints`), so the camera the readings imply is
    L · camera_in_base; eye-in-hand the last joint's offset d6 turns them by R = FK(q)⁻¹ FK(q + d6 e6)
    on the flange's side, and the camera they imply is R⁻¹ · camera_in_effector."""
    camera = np.asarray(truth[SENSOR_NAME[setup]], float)
    if "joint_offsets_deg" not in options:
        return camera
    robot, q = lab_robot(), np.zeros((1, 6))
    joint = 0 if setup == "eye_to_hand" else 5
    turned = q.copy()
    turned[0, joint] = np.radians(options["joint_offsets_deg"][joint])
    moved, still = robot.effector_in_base_m(turned)[0], robot.effector_in_base_m(q)[0]
    if setup == "eye_to_hand":
        return moved @ np.linalg.inv(still) @ camera
    return np.linalg.inv(np.linalg.inv(still) @ moved) @ camera


def recovered(arm: dict, model: str, options: dict) -> np.ndarray:
    """Each fitted component's error in units of its 1σ (NaN where the model was not fitted)."""
    entry = arm["models"].get(model)
    if entry is None:
        return np.full(1, np.nan)
    if model == "joint_offsets":
        true = np.asarray(options["joint_offsets_deg"])[[int(q[1:]) - 1 for q in entry["parameters"]["joints"]]]
        found, sigma = entry["parameters"]["offsets_deg"], entry["sigma"]["offsets_deg"]
    else:
        true, found, sigma = options["position_error"], entry["parameters"]["B"], entry["sigma"]["B"]
    return (np.ravel(found) - np.ravel(true)) / np.ravel(sigma)


def calibrated(folder: Path, work: Path) -> tuple[dict, dict]:
    found = calibrate_session(folder, work / "results" / folder.name, bootstrap=0)
    return found, yaml.safe_load((folder / "truth.yaml").read_text())


def one(study: str, seed: int, work: Path, poses: int | None = None) -> dict:
    scenario, shape, model = STUDIES[study]
    shape = shape if poses is None else {**shape, "poses": poses}
    options = planted(study, seed)
    found, truth = calibrated(simulate(work / f"{study}_{seed}", scenario, seed, {**shape, **options}), work)
    arm, cover = found["arm_model"], found["validation"]["coverage_68"]
    setup = shape.get("setup", "eye_to_hand")
    sensor = SENSOR_NAME[setup]
    answer = {sensor: found["methods"][found["method"]][sensor]}
    true_camera = reported_camera(truth, options, setup)
    row = {
        "seed": seed,
        "estimator": found["method"],
        "t estimators": found["method_choice"]["paired_t"],
        "arm model": arm["name"],
        **{f"t {name}": m.get("paired_t") for name, m in arm["models"].items() if name != "plain"},
        "used": len(found["methods"][found["method"]]["poses_used"]),  # the rest rejected as bad poses
        "LOO px": arm["loo_with"]["loo_px_median"],
        "plain LOO px": arm["loo_without"]["loo_px_median"],
        "answer mm": camera_error(answer, true_camera, sensor)[0],
        "its 1σ mm": float(np.linalg.norm(found["uncertainty"]["translation_mm"])),
        "in 68 %": cover["share"],
        "reported": cover["share_reported"],
        "1σ warned": any("1σ" in w or "held-out poses do not" in w for w in found["warnings"]),
    }
    if model is None:
        return row
    z = recovered(arm, model, options)
    row |= {f"|z| {model}": np.round(np.abs(z), 2).tolist(), "within 2σ": int((np.abs(z) <= WITHIN_SIGMA).sum())}
    row |= {
        "components": len(z),
        "model mm": camera_error(arm["models"].get(model, answer), true_camera, sensor)[0],
    }
    clean, clean_truth = calibrated(simulate(work / f"{study}_{seed}_clean", scenario, seed, shape), work)
    clean_answer = {sensor: clean["methods"][clean["method"]][sensor]}
    row |= {
        "clean mm": camera_error(clean_answer, clean_truth[sensor], sensor)[0],
        "clean estimator": clean["method"],
        "clean model": clean["arm_model"]["name"],
        "clean used": len(clean["methods"][clean["method"]]["poses_used"]),
        f"clean {model} mm": camera_error(clean["arm_model"]["models"][model], clean_truth[sensor], sensor)[0],
    }
    return row | {"ratio": row["answer mm"] / row["clean mm"]}


def rms(values) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def verdict(study: str, table: pd.DataFrame) -> bool:
    model = STUDIES[study][2]
    share = table["reported"].between(*COVERAGE) | table["1σ warned"]
    print(f"held-out points in the predicted 68 % region within {COVERAGE} (or a 1σ warning) on {share.mean():.0%}")
    if model is None:
        plain = float((table["arm model"] == "plain").mean())
        print(f"plain kept on {plain:.0%} of seeds (goal >= {PLAIN_GOAL:.0%})")
        return plain >= PLAIN_GOAL
    within = table["within 2σ"].sum() / table["components"].sum()
    ratio = rms(table["answer mm"]) / rms(table["clean mm"])
    chosen = float((table["arm model"] == model).mean())
    print(
        f"{model} chosen on {chosen:.0%} of seeds; plain kept on the clean sessions on "
        f"{(table['clean model'] == 'plain').mean():.0%}"
    )
    print(f"components within 2σ: {within:.0%} (goal >= {SHARE_GOAL:.0%})")
    print(
        f"{model} fit's camera error RMS: {rms(table['model mm']):.3f} mm on the offset sessions, "
        f"{rms(table[f'clean {model} mm']):.3f} mm on the clean ones (its own variance)"
    )
    print(
        f"the pipeline's answer (the model LOO chose): camera error RMS {rms(table['answer mm']):.3f} mm on the "
        f"offset sessions, {rms(table['clean mm']):.3f} mm on the same sessions rendered without; ratio of RMS "
        f"{ratio:.2f}, median per-seed ratio {table['ratio'].median():.2f} (goal <= {ERROR_RATIO_GOAL})"
    )
    return within >= SHARE_GOAL and ratio <= ERROR_RATIO_GOAL


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--study", choices=sorted(STUDIES), default="plain")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--poses", type=int, help="arm poses per session instead of the study's own")
    args = parser.parse_args()
    pd.set_option("display.width", 250)
    with tempfile.TemporaryDirectory(prefix="spotcal-arm-") as tmp:
        rows = []
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            rows.append(one(args.study, seed, Path(tmp), args.poses))
            line = pd.DataFrame(rows[-1:]).to_string(index=False, header=len(rows) == 1, float_format="{:.3f}".format)
            print(line, flush=True)
    table = pd.DataFrame(rows)
    print(table.to_string(index=False, float_format="{:.3f}".format))
    return 0 if verdict(args.study, table) else 1


if __name__ == "__main__":
    sys.exit(main())
