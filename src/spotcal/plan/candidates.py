"""Candidate arm poses: reachable (joint limits), plate fully in view with a margin, facing the
camera, above the table, and at a distance where the dots pass the detector's size filter.

A candidate is built the way an operator places the plate: choose where its centre should appear
in the image and how far from the camera, turn the plate to face the camera with the gripper
pointing away from the robot (the lab's posture, thesis §4.2), add a spin about the plate normal
and a small tilt, and ask the arm for joint angles (`spotcal.core.kinematics.solve_ik`). Every test is
made against the *guessed* ``camera_in_base``: the planner never knows the true one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from ..core.camera import Camera, project_px
from ..core.kinematics import random_starts, solve_ik
from ..core.lab import IMAGE_MARGIN_PX, MAX_FACING_DEG, TABLE_Z_M
from ..core.plate import DOT_RADIUS_M, plate_outline_in_plate_m
from ..core.rays import inside_image, rays_at
from ..core.robot import Robot
from ..core.transforms import Transform
from ..session.model import Detection, Plate

SIZE_MARGIN = 1.25  # predicted dot area this far inside [min_size, max_size]: thresholding trims edges
TABLE_CLEARANCE_M = 0.03  # the plate's lowest corner stays this far above the table
IK_RANDOM_STARTS = 2
WARM_STARTS = 2  # joint angles of the solved candidates placing the plate nearest: good IK starts


@dataclass(frozen=True)
class Reach:
    """Where a candidate may put the plate (defaults: the simulated lab, docs/planning.md)."""

    margin_px: float = IMAGE_MARGIN_PX
    max_facing_deg: float = MAX_FACING_DEG
    depth_m: tuple[float, float] = (0.40, 1.20)  # the colour boxes hold over this range (spotcal.sim.render.lit)
    max_spin_deg: float = 40.0
    max_tilt_deg: float = 20.0
    dot_radius_m: float = DOT_RADIUS_M
    table_z_m: float = TABLE_Z_M


@dataclass(frozen=True)
class Cell:
    """What the planner knows: robot, camera, plate, detector settings and the camera guess."""

    robot: Robot
    camera: Camera
    plate: Plate
    detection: Detection
    camera_in_base: Transform  # the current estimate or a prior guess
    reach: Reach = field(default_factory=Reach)


@dataclass(frozen=True)
class Candidate:
    q_rad: np.ndarray
    effector_in_base: Transform
    centre_px: np.ndarray  # (u, v) of the plate centre, distorted pixels (under the camera guess)
    depth_m: float  # plate centre's depth along the camera axis


def effector_matrices(candidates) -> np.ndarray:
    """(N, 4, 4) effector_in_base of a list of candidates."""
    return np.stack([c.effector_in_base.matrix for c in candidates]) if len(candidates) else np.zeros((0, 4, 4))


def _apply(matrices: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (P, 3) moved by each of the transforms (N, 4, 4): (N, P, 3)."""
    return points @ matrices[:, :3, :3].transpose(0, 2, 1) + matrices[:, None, :3, 3]


def dot_areas_px(plate_in_camera: np.ndarray, plate: Plate, dot_radius_m: float, camera: Camera) -> np.ndarray:
    """Predicted region size of each dot (N, 4), pixels, for plate_in_camera (N, 4, 4): the dot's disc
    foreshortened by the viewing angle and scaled by fx·fy/depth² (the lens distortion changes it
    by a few per cent only)."""
    dots = _apply(plate_in_camera, plate.dots_in_plate_m)
    normal = plate_in_camera[:, None, :3, 2]
    cosine = np.abs(np.sum(dots * normal, axis=-1)) / np.linalg.norm(dots, axis=-1)
    return np.pi * dot_radius_m**2 * camera.fx * camera.fy * cosine / dots[..., 2] ** 2


def problem(cell: Cell, q_rad) -> str | None:
    """Why the arm at ``q_rad`` is not a usable pose, or None."""
    if not cell.robot.within_limits(q_rad):
        return "outside the joint limits"
    return view_problem(cell, cell.robot.effector_in_base(q_rad))


def view_problem(cell: Cell, effector_in_base: Transform) -> str | None:
    """Why the plate, with the effector at ``effector_in_base``, would not be seen well, or None."""
    return view_problems(cell, effector_in_base.matrix[None])[0]


def view_problems(cell: Cell, effector_in_base: np.ndarray) -> list[str | None]:
    """`view_problem` of each of many effector poses (N, 4, 4) at once: the first test each fails."""
    plate_in_base = effector_in_base @ cell.plate.in_effector.matrix
    plate_in_camera = cell.camera_in_base.inverse().matrix @ plate_in_base
    r, outline = cell.reach, plate_outline_in_plate_m()
    depth_m, to_plate = plate_in_camera[:, 2, 3], plate_in_camera[:, :3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):  # plates behind the camera fail before these count
        cosine = -np.sum(plate_in_camera[:, :3, 2] * to_plate, axis=1) / np.linalg.norm(to_plate, axis=1)
        facing_deg = np.degrees(np.arccos(np.clip(cosine, -1, 1)))
        px = project_px(cell.camera, _apply(plate_in_camera, np.vstack([outline, cell.plate.dots_in_plate_m])))
        lowest_m = _apply(plate_in_base, outline)[..., 2].min(axis=1)
        areas = dot_areas_px(plate_in_camera, cell.plate, r.dot_radius_m, cell.camera)
    low, high = cell.detection.min_size * SIZE_MARGIN, cell.detection.max_size / SIZE_MARGIN
    problems = []
    for k in range(len(effector_in_base)):
        if depth_m[k] <= 0:
            problems.append("plate behind the camera")
        elif facing_deg[k] > r.max_facing_deg:
            problems.append(f"plate turned more than {r.max_facing_deg:g} degrees away from the camera")
        elif not inside_image(cell.camera, px[k], r.margin_px):
            problems.append(f"plate not inside the image with a {r.margin_px:g} px margin")
        elif lowest_m[k] < r.table_z_m + TABLE_CLEARANCE_M:
            problems.append("plate too close to the table")
        elif areas[k].min() < low or areas[k].max() > high:
            problems.append(
                f"dot sizes {areas[k].min():.0f}..{areas[k].max():.0f} px outside the size filter's "
                f"{low:.0f}..{high:.0f} px"
            )
        else:
            problems.append(None)
    return problems


def facing_effector_rotations(centre_in_base_m, camera_in_base: Transform, plate_in_effector: Transform) -> np.ndarray:
    """Effector rotations (N, 3, 3; base frame) that turn the plate at each centre (N, 3) straight at
    the camera, gripper radial.

    Lab posture: effector x along the plate normal and z pointing away from the robot's axis
    (the thesis mounting has the plate normal on effector x); for another mounting the posture is
    turned by the smallest rotation that makes the plate face the camera. That turn is the same
    in every posture's own axes (the smallest rotation taking the mounting's plate normal to x).
    """
    normal = camera_in_base.translation_m - centre_in_base_m
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    radial = centre_in_base_m * [1.0, 1.0, 0.0]
    radial = radial - np.sum(radial * normal, axis=1, keepdims=True) * normal
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    posture = np.stack([normal, np.cross(radial, normal), radial], axis=-1)
    turn, _ = Rotation.align_vectors([1.0, 0.0, 0.0], plate_in_effector.rotation[:, 2])
    return posture @ turn.as_matrix()


def target_poses(cell: Cell, centre_px, depth_m, spin_rad, tilt_rotvec) -> np.ndarray:
    """The effector poses (N, 4, 4, effector_in_base) that show the plate centre at each of
    ``centre_px`` (N, 2), ``depth_m`` (N) from the camera, spun by ``spin_rad`` (N) about the plate
    normal and tilted by ``tilt_rotvec`` (N, 3)."""
    centre_px = np.asarray(centre_px, float).reshape(-1, 2)
    rays = rays_at(cell.camera, centre_px[:, 0], centre_px[:, 1])
    centre = cell.camera_in_base.apply(np.asarray(depth_m, float)[:, None] * rays)
    mount = cell.plate.in_effector.rotation
    facing = facing_effector_rotations(centre, cell.camera_in_base, cell.plate.in_effector)
    normal = facing @ mount[:, 2]
    spin = Rotation.from_rotvec(np.asarray(spin_rad, float)[:, None] * normal)
    turn = Rotation.from_rotvec(np.asarray(tilt_rotvec, float).reshape(-1, 3)) * spin
    plate_in_base = np.zeros((len(centre), 4, 4))
    plate_in_base[:, :3, :3] = turn.as_matrix() @ facing @ mount
    plate_in_base[:, :3, 3], plate_in_base[:, 3, 3] = centre, 1.0
    return plate_in_base @ cell.plate.in_effector.inverse().matrix


def target_pose(cell: Cell, centre_px, depth_m: float, spin_rad: float, tilt_rotvec) -> Transform:
    """The effector pose that shows the plate centre at ``centre_px``, ``depth_m`` from the camera."""
    matrix = target_poses(cell, [centre_px], [depth_m], [spin_rad], [tilt_rotvec])[0]
    return Transform.from_rotation_translation(matrix[:3, :3], matrix[:3, 3], "effector", "base")


def _solved(cell: Cell, target: Transform, centre_px, depth_m: float, starts) -> Candidate | None:
    q = solve_ik(cell.robot, target, starts)
    if q is None or problem(cell, q) is not None:
        return None
    return Candidate(q, cell.robot.effector_in_base(q), np.asarray(centre_px, float), float(depth_m))


def candidate_at(cell: Cell, centre_px, depth_m: float, spin_rad: float, tilt_rotvec, starts) -> Candidate | None:
    """A usable pose placing the plate as asked, or None (unreachable or failing a `problem` test)."""
    target = target_pose(cell, centre_px, depth_m, spin_rad, tilt_rotvec)
    if view_problem(cell, target) is not None:  # IK is exact: a bad view stays bad, skip the costly solve
        return None
    return _solved(cell, target, centre_px, depth_m, starts)


def _random_placement(cell: Cell, rng) -> tuple[np.ndarray, float, float, np.ndarray]:
    r, cam = cell.reach, cell.camera
    edge = r.margin_px + 20
    centre_px = rng.uniform([edge, edge], [cam.width - 1 - edge, cam.height - 1 - edge])
    depth = rng.uniform(*r.depth_m)
    spin = np.radians(rng.uniform(-r.max_spin_deg, r.max_spin_deg))
    axis = rng.normal(size=3)
    tilt = np.radians(rng.uniform(0, r.max_tilt_deg)) * axis / np.linalg.norm(axis)
    return centre_px, depth, spin, tilt


def _where(cell: Cell, centre_px, depth_m) -> np.ndarray:
    """A placement as a point (u, v, depth·fx) in pixels, for finding the nearest solved one."""
    return np.array([*centre_px, depth_m * cell.camera.fx])


def _nearest(where: np.ndarray, q_rad: list[np.ndarray], wanted: np.ndarray) -> list[np.ndarray]:
    """Joint angles of the `WARM_STARTS` solved placements ``where`` (N, 3) nearest to ``wanted``."""
    near = np.argsort(np.linalg.norm(where - wanted, axis=1))[:WARM_STARTS] if len(q_rad) else []
    return [q_rad[i] for i in near]


def ik_starts(cell: Cell, known: list[Candidate], centre_px, depth_m: float, rng) -> list[np.ndarray]:
    """Joint angles of the ``known`` candidates nearest to the placement, then random ones."""
    where = np.array([_where(cell, c.centre_px, c.depth_m) for c in known]).reshape(-1, 3)
    warm = _nearest(where, [c.q_rad for c in known], _where(cell, centre_px, depth_m))
    return [*warm, *random_starts(cell.robot, rng, IK_RANDOM_STARTS)]


def sample_candidates(cell: Cell, count: int, rng, max_tries: int | None = None) -> list[Candidate]:
    """Up to ``count`` usable poses, placements uniform over the image, depth, spin and tilt.

    Every try's placement and random IK starts are drawn first, in the order a try draws them (so
    ``rng`` is used up by all ``max_tries``), and the view tests run on all placements at once;
    only placements in view are solved, in order, warm-started from the nearest solved ones.
    """
    tries = [
        (_random_placement(cell, rng), random_starts(cell.robot, rng, IK_RANDOM_STARTS))
        for _ in range(max_tries or 6 * count)
    ]
    targets = target_poses(cell, *(np.array([placement[k] for placement, _ in tries]) for k in range(4)))
    found: list[Candidate] = []
    where = np.zeros((count, 3))
    for ((centre_px, depth, _, _), starts), target, why in zip(tries, targets, view_problems(cell, targets)):
        if len(found) == count:
            break
        if why is not None:
            continue
        here = _where(cell, centre_px, depth)
        warm = _nearest(where[: len(found)], [c.q_rad for c in found], here)
        pose = Transform.from_rotation_translation(target[:3, :3], target[:3, 3], "effector", "base")
        candidate = _solved(cell, pose, centre_px, depth, [*warm, *starts])
        if candidate is not None:
            where[len(found)] = here
            found.append(candidate)
    return found
