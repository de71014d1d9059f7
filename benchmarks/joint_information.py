"""Why joint offsets cost the IRp-6 twin's camera its accuracy (issue 25's twin must-show), predicted
from the engine's own Fisher information (`calibrate.uncertainty.data_information` with the
`joint_offsets` model), no rendering: at the true poses of the twin's sessions, how many times the
camera position's 1σ grows when the offsets are estimated beside it (`joints.sensor_position_growth`,
what `benchmarks/arm_twin.py` measures as the ratio of the answers' true errors), the growth with one
offset alone, the offsets' 1σ and the camera component each is most correlated with.

Designs (``--spread``): ``lab``, the poses of `arm_twin.py`'s joint studies; ``wide``, the board held
with the simulator's ``pose_spread wide``; ``planned``, the planner's choice (`plan.planner.greedy`,
then `exchange`, criterion ``a`` with the offsets weighed as `plan.general.arm_weights` weighs them)
of ``--poses`` from ``--pool`` wide poses (eye-in-hand: its own), knowing the true rig: what a plan
for the joint model can do with that spread. ``--setup eye_in_hand``: the camera on the wrist
(`sim.boards`), its camera_in_effector's position instead; q1's offset fitted, q6's not.

    PYTHONPATH=src .venv/bin/python benchmarks/joint_information.py [--scenario charuco|chessboard|lab]
        [--spread lab|wide|planned] [--setup eye_to_hand|eye_in_hand] [--seeds 10] [--poses 16] [--pool 200]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
import pandas as pd

from spotcal.calibrate.joints import JointOffsets, joint_name, sensor_position_growth
from spotcal.calibrate.points import PointData
from spotcal.calibrate.uncertainty import camera_covariance, data_information
from spotcal.core.camera import project_px
from spotcal.core.transforms import Transform
from spotcal.plan.general import arm_weights
from spotcal.plan.information import prior_information, simulator_noise
from spotcal.plan.planner import Target, exchange, greedy
from spotcal.sim.arm import lab_robot
from spotcal.sim.boards import board_camera, board_scenario
from spotcal.sim.options import Options
from spotcal.sim.scenarios import lab

# detection noise as the ML fit finds it on the twin's ChArUco sessions (per pose and point, px; its
# per-frame level comes out 0): the robot's repeatability (the simulator's) dominates at these poses
FLOOR_PX = 0.03
FRAMES = {"lab": 2}  # frames per pose as arm_twin.py's studies take them (boards: 1)
SENSOR = ("rx", "ry", "rz", "x", "y", "z")


def twin_poses(scenario: str, seed: int, poses: int, spread: str, setup: str):
    """(q (N, 6) true joints, target_in_camera (N Transforms), points (M, 3), sensor, mount, the
    scenario) of a twin session."""
    if scenario == "lab":
        sc = lab(board_camera(None), seed, Options(poses=poses, frames=FRAMES["lab"]))
        views = [p.plate_in_camera for p in sc.poses]
        mount = Transform.from_matrix(sc.plate_in_effector.matrix, "target", "effector")
        return np.stack([p.q_true_rad for p in sc.poses]), views, sc.plate.dots_in_plate_m, sc.camera_in_base, mount, sc
    sc = board_scenario(scenario, board_camera(None), seed, Options(poses=poses, pose_spread=spread, setup=setup))
    views = [p.target_in_camera for p in sc.poses]
    return np.stack([p.q_true_rad for p in sc.poses]), views, sc.target.points_m, sc.rig, sc.target.mount, sc


def pose_information(scenario: str, seed: int, poses: int, spread: str, setup: str):
    """(N, p, p) each pose's information on the sensor and the offsets, and the offsets' model."""
    q, views, points, sensor, mount, sc = twin_poses(scenario, seed, poses, spread, setup)
    robot = lab_robot()
    pixels = np.stack([project_px(sc.camera, view.apply(points)) for view in views])
    inside = (
        (pixels >= 0).all(axis=-1) & (pixels[..., 0] <= sc.camera.width - 1) & (pixels[..., 1] <= sc.camera.height - 1)
    )
    data = PointData(
        poses=np.arange(len(q)),
        effector_in_base=robot.effector_in_base_m(q),
        pixels_px=np.where(inside[..., None], pixels, np.nan),  # eye-in-hand ChArUco views may show part
        frames=np.full(len(q), FRAMES.get(scenario, 1)),
        target_points_m=points,
        setup=setup,
        joints_rad=q,
        robot=robot,
    )
    offsets = JointOffsets.zero(data, estimate_mount=False)
    noise = simulator_noise(0.0, FLOOR_PX)
    return data_information(data, sensor, mount, sc.camera, noise, False, offsets), offsets


def planned(information: np.ndarray, offsets: JointOffsets, count: int) -> list[int]:
    """The planner's ``count`` of the candidates' information (N, p, p), the offsets weighed beside the sensor."""
    prior = prior_information(information.shape[-1])
    weights = arm_weights(offsets, None)
    first = greedy(prior, information, count, "a", Target(), weights)
    return exchange(prior, information, first, "a", Target(), weights)


def row(scenario: str, seed: int, spread: str, poses: int, pool: int, setup: str) -> dict:
    sampled = spread if spread != "planned" else ("wide" if setup == "eye_to_hand" else "lab")
    information, offsets = pose_information(scenario, seed, pool if spread == "planned" else poses, sampled, setup)
    chosen = planned(information, offsets, poses) if spread == "planned" else slice(None)
    total = information[chosen].sum(axis=0)
    full = np.linalg.inv(total)
    names = [joint_name(j) for j in offsets.joints]
    correlation = full / np.sqrt(np.outer(np.diag(full), np.diag(full)))
    out = {
        "seed": seed,
        "plain mm": float(np.sqrt(np.trace(camera_covariance(total[:6, :6])[3:, 3:]))) * 1e3,
        "joint mm": float(np.sqrt(np.trace(full[3:6, 3:6]))) * 1e3,
        "growth": sensor_position_growth(total, 6),
    }
    for k, name in enumerate(names):
        strongest = int(np.argmax(np.abs(correlation[6 + k, :6])))
        out |= {
            f"{name} alone": sensor_position_growth(total, 6, [k]),
            f"{name} 1σ deg": float(np.degrees(np.sqrt(full[6 + k, 6 + k]))),
            f"{name} corr": f"{SENSOR[strongest]} {correlation[6 + k, strongest]:+.2f}",
        }
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", choices=("charuco", "chessboard", "lab"), default="charuco")
    parser.add_argument("--spread", choices=("lab", "wide", "planned"), default="lab")
    parser.add_argument("--setup", choices=("eye_to_hand", "eye_in_hand"), default="eye_to_hand")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--poses", type=int, default=16)
    parser.add_argument("--pool", type=int, default=200, help="wide poses the planner chooses from")
    args = parser.parse_args()
    if args.scenario == "lab" and (args.spread != "lab" or args.setup != "eye_to_hand"):
        parser.error("the four-dot lab scenario is eye-to-hand with one spread (lab)")
    if args.setup == "eye_in_hand" and args.spread == "wide":
        parser.error("pose_spread wide is an eye-to-hand option (the planner chooses from eye-in-hand's own poses)")
    pd.set_option("display.width", 250)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    table = pd.DataFrame([row(args.scenario, s, args.spread, args.poses, args.pool, args.setup) for s in seeds])
    print(table.to_string(index=False, float_format="{:.3f}".format))
    rms = np.sqrt((table[["plain mm", "joint mm"]] ** 2).mean())
    alone = ", ".join(f"{c.split()[0]} {table[c].median():.2f}" for c in table.columns if c.endswith("alone"))
    print(
        f"{args.scenario} {args.setup}, {args.spread}, {args.poses} poses: camera position 1σ RMS over seeds "
        f"{rms['plain mm']:.3f} mm plain, {rms['joint mm']:.3f} mm with the offsets estimated: growth "
        f"{rms['joint mm'] / rms['plain mm']:.2f} (per seed median {table['growth'].median():.2f}); one offset "
        f"alone, median: {alone}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
