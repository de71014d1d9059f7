"""The board scenarios (spotcal-session/2): a chessboard, a ChArUco board or a circle grid
(symmetric or asymmetric), in either setup.

* **eye-to-hand**: the board in the gripper, face up, under the lab camera (`spotcal.core.lab.LAB_CAMERA_IN_BASE`),
  posed as the lab plate is (`scenarios.held_candidate`) but nearer (0.55-0.8 m from the camera),
  turned and tilted more, since the intrinsics are estimated from these views too
  (``pose_spread`` ``lab``); ``wide`` spreads the arm's joints further (`E2H_SPREADS`).
* **eye-in-hand**: the camera on the wrist (`CAMERA_IN_EFFECTOR`), the board lying on the table in
  front of the robot; the arm moves the camera over a cap around it, 0.45-0.75 m away, up to 35°
  off the vertical, turned through a full circle about its axis (so some views see the board half a
  turn round, where a chessboard's numbering would flip).

The robot reports its poses as the lab's does (`scenarios.reported_joints`: repeatability, encoder
offsets, a corrupted pose). Nothing here touches pixels.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import partial

import numpy as np
from scipy.spatial.transform import Rotation

from ..core.camera import Camera, project_px
from ..core.kinematics import random_starts, solve_ik
from ..core.lab import LAB_CAMERA_IN_BASE, TABLE_Z_M
from ..core.transforms import Transform
from ..session.targets import (
    MOUNT_PARENT,
    Target,
    asymmetric_circles_points_m,
    card_corners_m,
    charuco_board,
    charuco_points_m,
    chessboard_colours_break_half_turn,
    chessboard_points_m,
    point_symmetries,
)
from . import arm
from .options import Options
from .scenarios import held_candidate, report_joints, stream

# The boards as session.yaml's target blocks: one count of corners even and one odd, so that a
# chessboard's colours tell its ends apart; squares big enough for 5 px marker cells at 1 m. The
# symmetric circle grid looks the same turned half a turn: only the robot numbers it (mount unknown).
BOARDS = {
    "chessboard": {"type": "chessboard", "pattern": [9, 6], "square": 0.025},
    "charuco": {"type": "charuco", "pattern": [6, 4], "square": 0.035, "marker": 0.026, "dictionary": "DICT_4X4_50"},
    "circles": {"type": "circles", "pattern": [7, 5], "spacing": 0.035},
    "asymmetric_circles": {"type": "asymmetric_circles", "pattern": [4, 11], "spacing": 0.02},
}
DEFAULT_POSES = 20


@dataclass(frozen=True)
class HeldSpread:
    """How the held board's poses spread (eye-to-hand): its distance from the camera, the gripper's
    spin about the board's normal (its heading: which way the arm reaches in), the tilt, and how far
    the face may turn from the camera."""

    distance_m: tuple[float, float]
    spin_deg: float
    tilt_deg: float
    max_facing_deg: float


# ``wide``: every heading the arm can reach and more tilt, a little nearer and farther: the lower and
# upper arm's angles vary 2-3 times as much, which joint offsets need (docs/calibration.md, "On the
# twin: the arm models"); no farther: boards up to 1.1 m away left the plain answer 1.2-1.7x as far
# off on the sessions without offsets (docs/history/calibration.md).
E2H_SPREADS = {
    "lab": HeldSpread((0.55, 0.8), 60.0, 35.0, 50.0),
    "wide": HeldSpread((0.5, 0.85), 180.0, 50.0, 55.0),
}
E2H_GRIP_M = 0.24  # board centre along the gripper axis: the card clears the 6 cm fingers
EIH_DISTANCE_M = (0.5, 0.75)
EIH_OFF_VERTICAL_DEG = 35.0
EIH_AIM_M = 0.03  # the camera aims this far (1 sigma) off the board centre
EIH_BOARD_CENTRE_M = (0.80, 0.0)  # on the table, base x, y
# Camera on the wrist: looking along the gripper, 6.5 cm off its axis, turned 90° and tilted 3°.
CAMERA_IN_EFFECTOR = Transform.from_rotation_translation(
    Rotation.from_euler("zx", [90, 3], degrees=True).as_matrix(), [0.065, 0.0, 0.035], "camera", "effector"
)
IMAGE_MARGIN_PX = 4
PARTIAL_SHARE = 0.6  # eye-in-hand ChArUco: views with this share of the corners in the image count
MAX_RAY = 0.6  # |x/z|, |y/z| beyond which the lens model is extrapolated (cf. render.draw_arm)


@dataclass
class BoardPose:
    pose: int
    target_in_camera: Transform
    effector_in_base: Transform
    q_true_rad: np.ndarray
    q_reported_rad: np.ndarray | None = None
    arm_points_in_camera_m: np.ndarray | None = None  # eye-to-hand: the arm, drawn under the board


@dataclass
class BoardScenario:
    name: str
    setup: str
    camera: Camera
    target: Target  # its mount is the true one
    stated_mount: Transform  # what session.yaml says (the true one unless the options offset it)
    rig: Transform  # camera_in_base (eye-to-hand) or camera_in_effector (eye-in-hand)
    poses: list[BoardPose]
    frames_per_pose: int

    @property
    def spec(self) -> dict:
        return BOARDS[self.name]


def board_target(name: str, mount: Transform) -> Target:
    spec = BOARDS[name]
    pattern = tuple(spec["pattern"])
    if spec["type"] == "charuco":
        board = charuco_board(pattern, spec["square"], spec["marker"], spec["dictionary"])
        points = charuco_points_m(board)
        return Target("charuco", points, mount, True, True, pattern, spec["square"], spec["marker"], spec["dictionary"])
    if spec["type"] == "chessboard":
        points = chessboard_points_m(pattern, spec["square"])
        return Target("chessboard", points, mount, True, True, pattern, spec["square"])
    layout = asymmetric_circles_points_m if spec["type"] == "asymmetric_circles" else chessboard_points_m
    points = layout(pattern, spec["spacing"])
    return Target(spec["type"], points, mount, True, True, pattern, spacing_m=spec["spacing"])


def mount_can_be_known(target: Target) -> bool:
    """False for a grid whose numbering only the robot fixes, up to a half turn (`spotcal.detect.numbering`)."""
    symmetric = "half_turn" in point_symmetries(target.points_m)
    return not symmetric or (target.type == "chessboard" and chessboard_colours_break_half_turn(target.pattern))


def grid_centre_m(target: Target) -> np.ndarray:
    return target.points_m.mean(axis=0)


def _nominal_e2h_mount(target: Target) -> Transform:
    """Board face towards effector x (up, as the plate's), its y along −effector z, centred on the gripper axis."""
    rotation = np.column_stack([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])
    centre = np.array([0.003, 0.0, E2H_GRIP_M])
    return Transform.from_rotation_translation(
        rotation, centre - rotation @ grid_centre_m(target), "target", "effector"
    )


def _nominal_eih_mount(target: Target) -> Transform:
    """Board lying face up on the table: z (into the board) down, x along base y."""
    rotation = np.column_stack([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    centre = np.array([*EIH_BOARD_CENTRE_M, TABLE_Z_M])
    return Transform.from_rotation_translation(rotation, centre - rotation @ grid_centre_m(target), "target", "base")


def facing_deg(target_in_camera: Transform) -> float:
    """Angle between the board's printed face (−z: z runs into the board) and the way to the camera."""
    towards = -target_in_camera.translation_m / np.linalg.norm(target_in_camera.translation_m)
    return float(np.degrees(np.arccos(np.clip(-target_in_camera.rotation[:, 2] @ towards, -1, 1))))


def _in_view(camera: Camera, target: Target, target_in_camera: Transform, partial: bool) -> bool:
    """The whole card inside the image (a detector needs a board's outer squares and whole circles),
    or with ``partial``, `PARTIAL_SHARE` of the points; and nothing where the lens model is extrapolated."""
    corners = target_in_camera.apply(card_corners_m(target))
    if np.any(corners[:, 2] < 0.05) or np.any(np.abs(corners[:, :2] / corners[:, 2:]) > MAX_RAY):
        return False
    shown = target.points_m if partial else card_corners_m(target)
    px = project_px(camera, target_in_camera.apply(shown))
    inside = (
        (px[:, 0] >= IMAGE_MARGIN_PX)
        & (px[:, 0] <= camera.width - 1 - IMAGE_MARGIN_PX)
        & (px[:, 1] >= IMAGE_MARGIN_PX)
        & (px[:, 1] <= camera.height - 1 - IMAGE_MARGIN_PX)
    )
    return bool(inside.mean() >= PARTIAL_SHARE if partial else inside.all())


def _e2h_pose(
    index, robot, mount: Transform, target: Target, camera: Camera, rng, spread: HeldSpread
) -> BoardPose | None:
    """A held-board pose, or None when the board would not show whole or the arm cannot reach it
    (the view is checked first: it is cheap, the inverse kinematics is not)."""
    centre, rotation = held_candidate(camera, rng, spread.distance_m, spread.spin_deg, spread.tilt_deg, margin_px=150)
    grip = mount.apply(grid_centre_m(target))[0]
    wanted = Transform.from_rotation_translation(rotation, centre - rotation @ grip, "effector", "base")
    in_camera = LAB_CAMERA_IN_BASE.inverse() @ wanted @ mount
    if facing_deg(in_camera) > spread.max_facing_deg or not _in_view(camera, target, in_camera, partial=False):
        return None
    guess = np.array([np.arctan2(centre[1], centre[0]), -1.4, 0.3, 0.0, 0.0, 0.0])
    q = solve_ik(robot, wanted, [guess, *random_starts(robot, rng, 3)])
    if q is None:
        return None
    effector = robot.effector_in_base(q)
    in_camera = LAB_CAMERA_IN_BASE.inverse() @ effector @ mount
    points = LAB_CAMERA_IN_BASE.inverse().apply(arm.arm_points_in_base(robot, q))
    return BoardPose(index, in_camera, effector, q, arm_points_in_camera_m=points)


def _eih_camera(mount: Transform, target: Target, rng) -> Transform:
    """A camera pose over the board: on a cap around it, aimed near its centre, turned freely."""
    centre = mount.apply(grid_centre_m(target))[0]
    tilt = np.radians(rng.uniform(0, EIH_OFF_VERTICAL_DEG))
    azimuth = rng.uniform(-np.pi, np.pi)
    direction = np.array([np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), np.cos(tilt)])
    position = centre + rng.uniform(*EIH_DISTANCE_M) * direction
    aim = centre + np.array([*rng.normal(0, EIH_AIM_M, 2), 0.0])
    z = (aim - position) / np.linalg.norm(aim - position)
    x = np.cross(z, [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    look = np.column_stack([x, np.cross(z, x), z])
    roll = Rotation.from_rotvec([0, 0, rng.uniform(-np.pi, np.pi)]).as_matrix()
    return Transform.from_rotation_translation(look @ roll, position, "camera", "base")


def _eih_pose(index, robot, mount: Transform, target: Target, camera: Camera, rng) -> BoardPose | None:
    camera_in_base = _eih_camera(mount, target, rng)
    if not _in_view(camera, target, camera_in_base.inverse() @ mount, partial=target.type == "charuco"):
        return None
    wanted = camera_in_base @ CAMERA_IN_EFFECTOR.inverse()
    position = wanted.translation_m
    guess = np.array([np.arctan2(position[1], position[0]), -1.2, 0.4, 0.0, 0.0, 0.0])
    q = solve_ik(robot, wanted, [guess, *random_starts(robot, rng, 3)])
    if q is None:
        return None
    effector = robot.effector_in_base(q)
    return BoardPose(index, (effector @ CAMERA_IN_EFFECTOR).inverse() @ mount, effector, q)


def board_camera(megapixels: float | None) -> Camera:
    """The thesis camera, or with ``megapixels`` its pixel grid scaled to about that many million
    pixels, 4:3, sides multiples of 16: the same field of view and lens (the focal lengths and the
    principal point, pixel centres at integers, scale with the pixels; the distortion is in the rays)."""
    camera = Camera()
    if megapixels is None:
        return camera
    width = 16 * max(1, round(np.sqrt(megapixels * 1e6 * 4 / 3) / 16))
    height = width * 3 // 4
    su, sv = width / camera.width, height / camera.height
    return replace(
        camera,
        width=width,
        height=height,
        fx=camera.fx * su,
        fy=camera.fy * sv,
        cx=(camera.cx + 0.5) * su - 0.5,
        cy=(camera.cy + 0.5) * sv - 0.5,
    )


def board_scenario(name: str, camera: Camera, seed: int, opts: Options) -> BoardScenario:
    """``name`` "chessboard" or "charuco" in ``opts.setup``, ``opts.poses`` (20) x ``opts.frames`` (1)."""
    n_poses, frames = opts.poses or DEFAULT_POSES, opts.frames or 1
    setup, robot = opts.setup, arm.lab_robot()
    placeholder = Transform.identity("target", MOUNT_PARENT[setup])
    target = board_target(name, placeholder)
    stated = _nominal_e2h_mount(target) if setup == "eye_to_hand" else _nominal_eih_mount(target)
    mount = stated
    if not opts.in_effector_known:
        mount = arm.offset_by(stated, stream(seed, "mounting"), opts.plate_offset_m, opts.plate_offset_deg)
    target = board_target(name, mount)
    planner = partial(_e2h_pose, spread=E2H_SPREADS[opts.pose_spread]) if setup == "eye_to_hand" else _eih_pose
    rng = stream(seed, f"{name} {setup} poses")
    poses: list[BoardPose] = []
    for _ in range(400 * n_poses):
        if len(poses) == n_poses:
            break
        pose = planner(len(poses), robot, mount, target, camera, rng)
        if pose is not None:
            poses.append(pose)
    if len(poses) < n_poses:
        raise RuntimeError(f"{name}: found only {len(poses)} of {n_poses} reachable poses with the board in view")
    report_joints(robot, poses, stream(seed, "reported poses"), opts)
    rig = LAB_CAMERA_IN_BASE if setup == "eye_to_hand" else CAMERA_IN_EFFECTOR
    return BoardScenario(name, setup, camera, target, stated, rig, poses, frames)
