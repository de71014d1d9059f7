"""The default sessions: where the plate is at every pose (thesis §3.3 experiments and §5).

Each scenario returns a `Scenario`: the true geometry of every pose and what the operator or
the robot would have written down about it. Nothing here touches pixels.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial.transform import Rotation

from ..core.camera import Camera, project_px
from ..core.kinematics import random_starts, solve_ik
from ..core.lab import IMAGE_MARGIN_PX, LAB_CAMERA_IN_BASE, MAX_FACING_DEG
from ..core.plate import plate_outline_in_plate_m
from ..core.rays import inside_image
from ..core.transforms import Transform
from ..session.model import Plate
from . import arm, scene
from .options import Options

LAB_DISTANCE_M = (1.0, 1.2)
LAB_MIN_SPACING_M = 0.06  # between plate centres, so the poses spread over the workspace
TILT_BOARD_M = 0.30
STUD_M = 0.0045  # DUPLO stud height: the part of a stack the nominal 2 cm per brick leaves out
# Table 2: the two points the robot was sent to, measured with a ruler (base frame, metres).
TABLE2_POINTS_M = ((0.999, 0.243, 0.020), (0.976, -0.259, 0.092))
RULER_M = 0.005
CORRUPTION = (0.05, 5.0)  # metres, degrees
# Upside down as a picture can hang upside down: half a turn about the plate normal (the face with
# the dots still towards the camera, thesis footnote 6), so the red dot sits where dot 3 belongs.
TURN = Transform.from_rotation_translation(np.diag([-1.0, -1.0, 1.0]), np.zeros(3), "plate", "plate")
DEFAULTS = {  # scenario: (poses, frames per pose)
    "lab": (17, 10),
    "still": (1, 30),
    "height": (8, 10),
    "tilt": (6, 10),
    "dot_search": (5, 10),
}


def stream(seed: int, name: str) -> np.random.Generator:
    """An independent random stream per purpose, so one option never reshuffles the others."""
    return np.random.default_rng([seed, zlib.crc32(name.encode())])


@dataclass
class SimPose:
    pose: int
    plate_in_camera: Transform
    plate_in_base: Transform
    effector_in_base: Transform | None = None  # true arm pose (calibration sessions)
    q_true_rad: np.ndarray | None = None
    q_reported_rad: np.ndarray | None = None  # what the controller reports
    known: dict = field(default_factory=dict)  # static sessions: height, tilt, gx, gy, gz
    arm_points_in_camera_m: np.ndarray | None = None
    upside_down: bool = False


@dataclass
class Scenario:
    name: str
    kind: str
    camera: Camera
    plate: Plate  # as session.yaml states it
    camera_in_base: Transform
    plate_in_effector: Transform | None  # the true one (as mounted; see SimPose.upside_down)
    poses: list[SimPose]
    frames_per_pose: int
    extra: dict = field(default_factory=dict)  # further session.yaml keys


def _mounting(opts: Options, rng) -> Transform:
    """The true plate_in_effector before any flip: the thesis one, or that one moved by the offset."""
    nominal = Plate().in_effector
    if opts.in_effector_known:
        return nominal
    return arm.offset_by(nominal, rng, opts.plate_offset_m, opts.plate_offset_deg)


def _turn_upside_down(poses: list, seed: int, opts: Options) -> None:
    """Turn the plate at ``opts.upside_down_poses`` randomly chosen poses (in place)."""
    if opts.upside_down_poses > len(poses):
        raise ValueError(f"upside_down_poses {opts.upside_down_poses} > {len(poses)} poses")
    for i in stream(seed, "upside down").choice(len(poses), opts.upside_down_poses, replace=False):
        pose = poses[i]
        pose.plate_in_base, pose.plate_in_camera = pose.plate_in_base @ TURN, pose.plate_in_camera @ TURN
        pose.upside_down = True


def _fits(camera: Camera, plate: Plate, plate_in_camera: Transform) -> bool:
    corners = np.vstack([plate_outline_in_plate_m(), plate.dots_in_plate_m])
    return inside_image(camera, project_px(camera, plate_in_camera.apply(corners)), IMAGE_MARGIN_PX)


def held_candidate(
    camera: Camera, rng, distance_m=LAB_DISTANCE_M, spin_deg: float = 40, tilt_deg: float = 15, margin_px: float = 70
) -> tuple[np.ndarray, np.ndarray]:
    """A target centre (base frame) inside the view and a target-facing-up effector rotation for it.

    The nominal gripper points radially away from the robot with its x axis (the plate normal of
    E_P T) up; the operator's hand adds a spin about the normal and a tilt.
    """
    u = rng.uniform(margin_px, camera.width - margin_px)
    v = rng.uniform(margin_px, camera.height - margin_px)
    ray = scene.rays(camera, np.array(u), np.array(v))
    centre = LAB_CAMERA_IN_BASE.apply(rng.uniform(*distance_m) * ray)[0]
    radial = np.array([centre[0], centre[1], 0.0]) / np.hypot(centre[0], centre[1])
    up = np.array([0.0, 0.0, 1.0])
    nominal = np.column_stack([up, np.cross(radial, up), radial])
    spin = Rotation.from_rotvec([np.radians(rng.uniform(-spin_deg, spin_deg)), 0, 0]).as_matrix()
    axis = rng.normal(size=2)
    tilt_axis = np.array([*axis / np.linalg.norm(axis), 0.0])
    tilt = Rotation.from_rotvec(np.radians(rng.uniform(0, tilt_deg)) * tilt_axis).as_matrix()
    return centre, tilt @ nominal @ spin


def _lab_pose(index: int, robot, mounting: Transform, camera: Camera, rng) -> SimPose | None:
    """One candidate arm pose, or None when the arm cannot reach it or the plate would not show well."""
    centre, effector_rotation = held_candidate(camera, rng)
    wanted_plate = Transform.from_rotation_translation(effector_rotation @ mounting.rotation, centre, "plate", "base")
    guess = np.array([np.arctan2(centre[1], centre[0]), -1.4, 0.3, 0.0, 0.0, 0.0])
    q = solve_ik(robot, wanted_plate @ mounting.inverse(), [guess, *random_starts(robot, rng, 3)])
    if q is None:
        return None
    effector_in_base = robot.effector_in_base(q)
    plate_in_base = effector_in_base @ mounting
    plate_in_camera = LAB_CAMERA_IN_BASE.inverse() @ plate_in_base
    if scene.facing_angle_deg(plate_in_camera) > MAX_FACING_DEG or not _fits(camera, Plate(), plate_in_camera):
        return None
    points = LAB_CAMERA_IN_BASE.inverse().apply(arm.arm_points_in_base(robot, q))
    return SimPose(index, plate_in_camera, plate_in_base, effector_in_base, q_true_rad=q, arm_points_in_camera_m=points)


def report_joints(robot, poses, rng, opts: Options) -> None:
    """Set every pose's ``q_reported_rad`` (`reported_joints`), the affine position error about the
    poses' mean position."""
    centre_m = np.mean([pose.effector_in_base.translation_m for pose in poses], axis=0)
    for pose in poses:
        pose.q_reported_rad = reported_joints(robot, pose, rng, opts, centre_m)


def misplaced(effector_in_base: Transform, position_error, centre_m) -> Transform:
    """The reading whose position t gives the true one as t + B (t - centre_m) (B: ``position_error``,
    row-major; None: the true pose). Its mean over poses is the true poses' mean, as the model has it."""
    if position_error is None:
        return effector_in_base
    b = np.reshape(position_error, (3, 3))
    position = np.linalg.solve(np.eye(3) + b, effector_in_base.translation_m + b @ centre_m)
    return Transform.from_rotation_translation(effector_in_base.rotation, position, "effector", "base")


def reported_joints(robot, pose, rng, opts: Options, centre_m) -> np.ndarray:
    """Joint angles as the controller reports them (the affine position error about ``centre_m``,
    repeatability, a corrupted reading, offsets); ``pose`` has ``pose`` (its id),
    ``effector_in_base`` and ``q_true_rad``."""
    q_true = pose.q_true_rad
    offsets = np.radians(opts.joint_offsets_deg or np.zeros(6))
    reading = misplaced(pose.effector_in_base, opts.position_error, centre_m)
    for _ in range(50):
        if pose.pose == opts.corrupt_pose:
            reported = arm.offset_by(reading, rng, *CORRUPTION)
        else:
            reported = arm.perturb(reading, rng, opts.repeatability_m, opts.repeatability_deg)
        q = solve_ik(robot, reported, [q_true])
        if q is not None:
            return q + offsets
    raise RuntimeError(f"pose {pose.pose}: no reachable reported pose near the true one")


def lab(camera: Camera, seed: int, opts: Options) -> Scenario:
    """Thesis §5: 17 arm poses x 10 frames, plate 1.0-1.2 m below the camera, spread over the view."""
    if opts.position_error is not None:  # session.yaml records it only for the boards (`options._board_opt`)
        raise ValueError("position_error is an option of the board scenarios")
    n_poses, frames = _shape("lab", opts)
    robot = arm.lab_robot()
    mounting = _mounting(opts, stream(seed, "mounting"))
    rng = stream(seed, "lab poses")
    poses: list[SimPose] = []
    for _ in range(400 * n_poses):
        if len(poses) == n_poses:
            break
        pose = _lab_pose(len(poses), robot, mounting, camera, rng)
        if pose is not None and all(
            np.linalg.norm(pose.plate_in_base.translation_m - p.plate_in_base.translation_m) > LAB_MIN_SPACING_M
            for p in poses
        ):
            poses.append(pose)
    if len(poses) < n_poses:
        raise RuntimeError(f"lab: found only {len(poses)} of {n_poses} reachable poses with the plate in view")
    report_joints(robot, poses, stream(seed, "reported poses"), opts)
    plate = replace(Plate(), in_effector_known=opts.in_effector_known)
    _turn_upside_down(poses, seed, opts)
    return Scenario("lab", "calibration", camera, plate, LAB_CAMERA_IN_BASE, mounting, poses, frames)


def _shape(name: str, opts: Options) -> tuple[int, int]:
    poses, frames = DEFAULTS[name]
    return opts.poses or poses, opts.frames or frames


def _flat_plate(centre_in_base, spin_rad: float, tilt_about_y_rad: float = 0.0) -> Transform:
    """A plate lying face up (z along base z), turned by ``spin_rad`` about its normal."""
    rotation = Rotation.from_euler("zy", [spin_rad, tilt_about_y_rad]).as_matrix()
    return Transform.from_rotation_translation(rotation, centre_in_base, "plate", "base")


def _below_image_point(camera: Camera, u: float, v: float, distance_m: float) -> np.ndarray:
    """The base-frame point ``distance_m`` below the camera (along its axis) that shows at (u, v)."""
    ray = scene.rays(camera, np.array(u), np.array(v))
    return LAB_CAMERA_IN_BASE.apply(distance_m * ray)[0]


def _static(name: str, camera: Camera, seed: int, opts: Options, placements) -> Scenario:
    """A static scenario from (plate_in_base, known columns) per pose."""
    poses = []
    for i, (plate_in_base, known) in enumerate(placements):
        in_camera = LAB_CAMERA_IN_BASE.inverse() @ plate_in_base
        if not _fits(camera, Plate(), in_camera):
            raise ValueError(f"{name}: the plate at pose {i} does not fit in the image; choose other options")
        poses.append(SimPose(i, in_camera, plate_in_base, known=known))
    _turn_upside_down(poses, seed, opts)
    extra = {"calibration": opts.calibration} if name == "dot_search" else {}
    return Scenario(name, "static", camera, Plate(), LAB_CAMERA_IN_BASE, None, poses, _shape(name, opts)[1], extra)


def still(camera: Camera, seed: int, opts: Options) -> Scenario:
    """Fig. 13-16: a still plate near the image centre at ``distance_m``."""
    rng = stream(seed, "still")
    n_poses, _ = _shape("still", opts)
    placements = []
    for _ in range(n_poses):
        centre = _below_image_point(
            camera, camera.width / 2 + rng.normal(0, 8), camera.height / 2 + rng.normal(0, 8), opts.distance_m
        )
        placements.append((_flat_plate(centre, rng.uniform(-np.pi, np.pi)), {}))
    return _static("still", camera, seed, opts, placements)


def height(camera: Camera, seed: int, opts: Options) -> Scenario:
    """Fig. 17: a flat plate raised by ``step_m`` per level; each re-placement shifts it a little."""
    rng = stream(seed, "height")
    n_levels, _ = _shape("height", opts)
    start = _below_image_point(camera, camera.width / 2, camera.height / 2, 1.0)
    spin = rng.uniform(-np.pi, np.pi)
    placements = []
    for k in range(n_levels):
        centre = start + [*rng.normal(0, 0.001, 2), k * opts.step_m]
        placements.append((_flat_plate(centre, spin + rng.normal(0, np.radians(0.5))), {"height": k * opts.step_m}))
    return _static("height", camera, seed, opts, placements)


def tilt(camera: Camera, seed: int, opts: Options) -> Scenario:
    """Fig. 18: the plate on a 30 cm board at ~0.8 m, one end raised by ``step_m`` per step.

    The ``tilt`` column is the nominal angle from the brick heights; the board end really rests on
    the top brick's studs, STUD_M higher (thesis §3.3: ~0.5 cm, worst at small angles), ±1 mm.
    """
    rng = stream(seed, "tilt")
    n_steps, _ = _shape("tilt", opts)
    hinge = _below_image_point(camera, camera.width / 2, camera.height / 2, 0.80) - [TILT_BOARD_M / 2, 0, 0]
    spin = rng.uniform(-np.pi, np.pi)
    placements = []
    for k in range(n_steps):
        nominal = np.arcsin(min(1.0, k * opts.step_m / TILT_BOARD_M))
        rise = k * opts.step_m + (STUD_M + rng.uniform(-0.001, 0.001) if k else 0.0)
        true_tilt = np.arcsin(np.clip(rise / TILT_BOARD_M, -1, 1))
        # the board runs from the hinge along +x; turning about +y by -tilt lifts its far end
        half = TILT_BOARD_M / 2
        centre = hinge + [half * np.cos(true_tilt), 0, half * np.sin(true_tilt)]
        placements.append((_flat_plate(centre, spin, -true_tilt), {"tilt": float(nominal)}))
    return _static("tilt", camera, seed, opts, placements)


def dot_search(camera: Camera, seed: int, opts: Options) -> Scenario:
    """Table 2: the plate laid at a few points; gx, gy, gz are those points as measured (±0.5 cm)."""
    rng = stream(seed, "dot_search")
    n_points, _ = _shape("dot_search", opts)
    points = [np.array(p) for p in TABLE2_POINTS_M[:n_points]]
    while len(points) < n_points:
        point = _below_image_point(
            camera, rng.uniform(120, camera.width - 120), rng.uniform(110, camera.height - 110), rng.uniform(1.05, 1.19)
        )
        if all(np.linalg.norm(point - p) > 0.12 for p in points):
            points.append(point)
    placements = []
    for point in points:
        measured = point + rng.uniform(-RULER_M, RULER_M, 3)
        known = dict(zip(("gx", "gy", "gz"), (float(x) for x in measured)))
        placements.append((_flat_plate(point, rng.uniform(-np.pi, np.pi)), known))
    return _static("dot_search", camera, seed, opts, placements)


SCENARIOS = {"lab": lab, "still": still, "height": height, "tilt": tilt, "dot_search": dot_search}
