"""Candidate arm poses: reachable (joint limits), plate fully in view with a margin, facing the
camera, above the table, and at a distance where the dots pass the detector's size filter.

A candidate is built the way an operator places the plate: choose where its centre should appear
in the image and how far from the camera, turn the plate to face the camera with the gripper
pointing away from the robot (the lab's posture, thesis §4.2), add a spin about the plate normal
and a small tilt, and ask the arm for joint angles (`spotcal.sim.arm.solve_ik`). Every test is
made against the *guessed* ``camera_in_base``: the planner never knows the true one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from ..core.camera import Camera, project_px
from ..core.robot import Robot
from ..core.transforms import Transform
from ..session.model import Detection, Plate
from ..sim import arm, render, scene
from ..sim.scenarios import IMAGE_MARGIN_PX, MAX_FACING_DEG

SIZE_MARGIN = 1.25  # predicted dot area this far inside [min_size, max_size]: thresholding trims edges
TABLE_CLEARANCE_M = 0.03  # the plate's lowest corner stays this far above the table
IK_RANDOM_STARTS = 2
WARM_STARTS = 2  # joint angles of the solved candidates placing the plate nearest: good IK starts


@dataclass(frozen=True)
class Reach:
    """Where a candidate may put the plate (defaults: the simulated lab, docs/planning.md)."""

    margin_px: float = IMAGE_MARGIN_PX
    max_facing_deg: float = MAX_FACING_DEG
    depth_m: tuple[float, float] = (0.40, 1.20)  # the colour boxes hold over this range (sim.render.lit)
    max_spin_deg: float = 40.0
    max_tilt_deg: float = 20.0
    dot_radius_m: float = scene.DOT_RADIUS_M
    table_z_m: float = render.TABLE_Z_M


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


def dot_areas_px(plate_in_camera: Transform, plate: Plate, dot_radius_m: float, camera: Camera) -> np.ndarray:
    """Predicted region size of each dot, pixels: the dot's disc foreshortened by the viewing angle
    and scaled by fx·fy/depth² (the lens distortion changes it by a few per cent only)."""
    dots = plate_in_camera.apply(plate.dots_in_plate_m)
    normal = plate_in_camera.rotation[:, 2]
    cosine = np.abs(dots @ normal) / np.linalg.norm(dots, axis=1)
    return np.pi * dot_radius_m**2 * camera.fx * camera.fy * cosine / dots[:, 2] ** 2


def problem(cell: Cell, q_rad) -> str | None:
    """Why the arm at ``q_rad`` is not a usable pose, or None."""
    if not cell.robot.within_limits(q_rad):
        return "outside the joint limits"
    return view_problem(cell, cell.robot.effector_in_base(q_rad))


def view_problem(cell: Cell, effector_in_base: Transform) -> str | None:
    """Why the plate, with the effector at ``effector_in_base``, would not be seen well, or None."""
    plate_in_base = effector_in_base @ cell.plate.in_effector
    plate_in_camera = cell.camera_in_base.inverse() @ plate_in_base
    r = cell.reach
    if plate_in_camera.translation_m[2] <= 0:
        return "plate behind the camera"
    if scene.facing_angle_deg(plate_in_camera) > r.max_facing_deg:
        return f"plate turned more than {r.max_facing_deg:g} degrees away from the camera"
    outline = np.vstack([scene.plate_outline_in_plate_m(), cell.plate.dots_in_plate_m])
    if not scene.inside_image(cell.camera, project_px(cell.camera, plate_in_camera.apply(outline)), r.margin_px):
        return f"plate not inside the image with a {r.margin_px:g} px margin"
    if plate_in_base.apply(scene.plate_outline_in_plate_m())[:, 2].min() < r.table_z_m + TABLE_CLEARANCE_M:
        return "plate too close to the table"
    areas = dot_areas_px(plate_in_camera, cell.plate, r.dot_radius_m, cell.camera)
    low, high = cell.detection.min_size * SIZE_MARGIN, cell.detection.max_size / SIZE_MARGIN
    if areas.min() < low or areas.max() > high:
        return f"dot sizes {areas.min():.0f}..{areas.max():.0f} px outside the size filter's {low:.0f}..{high:.0f} px"
    return None


def facing_effector_rotation(centre_in_base_m, camera_in_base: Transform, plate_in_effector: Transform) -> np.ndarray:
    """Effector rotation (base frame) that turns the plate straight at the camera, gripper radial.

    Lab posture: effector x along the plate normal and z pointing away from the robot's axis
    (the thesis mounting has the plate normal on effector x); for another mounting the posture is
    turned by the smallest rotation that makes the plate face the camera.
    """
    normal = camera_in_base.translation_m - centre_in_base_m
    normal /= np.linalg.norm(normal)
    radial = np.array([centre_in_base_m[0], centre_in_base_m[1], 0.0])
    radial = radial - (radial @ normal) * normal
    radial /= np.linalg.norm(radial)
    posture = np.column_stack([normal, np.cross(radial, normal), radial])
    plate_normal = posture @ plate_in_effector.rotation[:, 2]
    turn, _ = Rotation.align_vectors(normal, plate_normal)
    return turn.as_matrix() @ posture


def target_pose(cell: Cell, centre_px, depth_m: float, spin_rad: float, tilt_rotvec) -> Transform:
    """The effector pose that shows the plate centre at ``centre_px``, ``depth_m`` from the camera."""
    ray = scene.rays(cell.camera, np.array(centre_px[0]), np.array(centre_px[1]))
    centre = cell.camera_in_base.apply(depth_m * ray)[0]
    facing = facing_effector_rotation(centre, cell.camera_in_base, cell.plate.in_effector)
    normal = facing @ cell.plate.in_effector.rotation[:, 2]
    turn = Rotation.from_rotvec(np.asarray(tilt_rotvec, float)) * Rotation.from_rotvec(spin_rad * normal)
    plate_rotation = turn.as_matrix() @ facing @ cell.plate.in_effector.rotation
    plate_in_base = Transform.from_rotation_translation(plate_rotation, centre, "plate", "base")
    return plate_in_base @ cell.plate.in_effector.inverse()


def candidate_at(cell: Cell, centre_px, depth_m: float, spin_rad: float, tilt_rotvec, starts) -> Candidate | None:
    """A usable pose placing the plate as asked, or None (unreachable or failing a `problem` test)."""
    target = target_pose(cell, centre_px, depth_m, spin_rad, tilt_rotvec)
    if view_problem(cell, target) is not None:  # IK is exact: a bad view stays bad, skip the costly solve
        return None
    q = arm.solve_ik(cell.robot, target, starts)
    if q is None or problem(cell, q) is not None:
        return None
    return Candidate(q, cell.robot.effector_in_base(q), np.asarray(centre_px, float), float(depth_m))


def _random_placement(cell: Cell, rng) -> tuple[np.ndarray, float, float, np.ndarray]:
    r, cam = cell.reach, cell.camera
    edge = r.margin_px + 20
    centre_px = rng.uniform([edge, edge], [cam.width - 1 - edge, cam.height - 1 - edge])
    depth = rng.uniform(*r.depth_m)
    spin = np.radians(rng.uniform(-r.max_spin_deg, r.max_spin_deg))
    axis = rng.normal(size=3)
    tilt = np.radians(rng.uniform(0, r.max_tilt_deg)) * axis / np.linalg.norm(axis)
    return centre_px, depth, spin, tilt


def ik_starts(cell: Cell, known: list[Candidate], centre_px, depth_m: float, rng) -> list[np.ndarray]:
    """Joint angles of the ``known`` candidates nearest to the placement, then random ones."""
    if known:
        where = np.array([[*c.centre_px, c.depth_m * cell.camera.fx] for c in known])
        near = np.argsort(np.linalg.norm(where - [*centre_px, depth_m * cell.camera.fx], axis=1))[:WARM_STARTS]
        warm = [known[i].q_rad for i in near]
    else:
        warm = []
    return [*warm, *arm.random_starts(cell.robot, rng, IK_RANDOM_STARTS)]


def sample_candidates(cell: Cell, count: int, rng, max_tries: int | None = None) -> list[Candidate]:
    """Up to ``count`` usable poses, placements uniform over the image, depth, spin and tilt."""
    found: list[Candidate] = []
    for _ in range(max_tries or 6 * count):
        if len(found) == count:
            break
        placement = _random_placement(cell, rng)
        candidate = candidate_at(cell, *placement, ik_starts(cell, found, *placement[:2], rng))
        if candidate is not None:
            found.append(candidate)
    return found
