"""Synthetic rigs with known truth, both setups: what the general engine's tests and benchmarks fit.

A rig is a camera, a target of M points, the two unknowns (sensor and mount, `points`) and true
arm poses that show the target to the camera: each pose puts the target at a random spot of the
image's central part, at about ``distance_m``, tilted towards the camera by up to
`MAX_TILT_DEG` and spun about its normal; the arm pose follows from the chain
(chain_i = sensor · target_in_camera_i · mount⁻¹). Observations add per-pose pixel noise (frames
averaged, per-pose floor), the arm's effector-frame reading error, optional 3-D camera depth
noise, and optionally drop points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..core.camera import Camera, project_px
from ..core.transforms import Transform
from .ideal import noisy_readings
from .points import MOUNT_PARENT, SENSOR_PARENT, PointData, chain_of
from .refine import camera_points, points_in_parent
from .weighting import NoiseModel

MAX_TILT_DEG = 35.0
CAMERA = Camera(width=1280, height=1024, fx=1400.0, fy=1400.0, cx=640.0, cy=512.0, dist=(0.05, 0.0, 0.0, 0.0, 0.0))
IMAGE_SPREAD = 0.6  # fraction of the image width and height the target centres spread over


def board_points(columns: int, rows: int, pitch_m: float) -> np.ndarray:
    """(M, 3) a grid's points, id k at (pitch·(k mod columns), pitch·(k div columns), 0): the
    numbering of OpenCV's chessboard corners and of jin2023's ChArUco corners."""
    k = np.arange(columns * rows)
    return np.stack([pitch_m * (k % columns), pitch_m * (k // columns), np.zeros(len(k))], axis=1)


@dataclass(frozen=True)
class Rig:
    setup: str
    sensor: Transform  # the true camera_in_base or camera_in_effector
    mount: Transform  # the true target_in_effector or target_in_base
    effector_in_base: np.ndarray  # (N, 4, 4) true arm poses
    camera: Camera
    target_points_m: np.ndarray  # (M, 3)

    def chain(self) -> np.ndarray:
        return chain_of(self.effector_in_base, self.setup)


def _random_pose(rng, scale_m: float) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    out[:3, 3] = rng.normal(scale=scale_m, size=3)
    return out


@dataclass(frozen=True)
class Views:
    """Where `target_views` puts the target: its centre over ``spread`` of the image width and
    height, at the distance times a factor within ``depth_range``, tilted by up to ``max_tilt_deg``;
    a view is kept with at least ``needed`` of the points inside the image (None: all of them)."""

    spread: float = IMAGE_SPREAD
    depth_range: tuple[float, float] = (0.85, 1.15)
    max_tilt_deg: float = MAX_TILT_DEG
    needed: int | None = None


def target_views(camera: Camera, target_points_m, poses: int, distance_m: float, rng, views: Views | None = None):
    """(N, 4, 4) target_in_camera poses that show the target at about ``distance_m`` (module
    docstring; ``views``: where)."""
    where = Views() if views is None else views
    points = np.asarray(target_points_m, float)
    centre = points.mean(axis=0)
    needed = len(points) if where.needed is None else where.needed
    found = []
    while len(found) < poses:
        spot = (0.5 + where.spread * (rng.uniform(size=2) - 0.5)) * [camera.width, camera.height]
        depth = distance_m * rng.uniform(*where.depth_range)
        position = depth * np.r_[(spot - [camera.cx, camera.cy]) / [camera.fx, camera.fy], 1.0]
        azimuth, tilt = rng.uniform(0, 2 * np.pi), np.radians(where.max_tilt_deg) * np.sqrt(rng.uniform())
        turn = Rotation.from_rotvec(tilt * np.r_[np.cos(azimuth), np.sin(azimuth), 0])
        rotation = turn * Rotation.from_rotvec([0, 0, rng.uniform(-np.pi, np.pi)])
        view = np.eye(4)
        view[:3, :3] = rotation.as_matrix()
        view[:3, 3] = position - view[:3, :3] @ centre
        pixels = project_px(camera, points_in_parent(view[None], np.eye(4), points)[0])
        inside = ((pixels >= 0) & (pixels < [camera.width, camera.height])).all(axis=1)
        if inside.sum() >= needed:
            found.append(view)
    return np.stack(found)


def random_rig(
    setup: str,
    rng,
    poses: int = 20,
    camera: Camera | None = None,
    target_points_m=None,
    distance_m: float = 0.8,
    views: Views | None = None,
) -> Rig:
    """A rig of ``setup`` with a random sensor and mount and ``poses`` arm poses that see the target
    (placed as ``views`` says, `target_views`)."""
    camera = camera or CAMERA
    target = board_points(6, 4, 0.03) if target_points_m is None else np.asarray(target_points_m, float)
    sensor, mount = _random_pose(rng, 1.0 if setup == "eye_to_hand" else 0.1), _random_pose(rng, 0.1)
    chains = sensor @ target_views(camera, target, poses, distance_m, rng, views) @ np.linalg.inv(mount)
    return Rig(
        setup,
        Transform.from_matrix(sensor, "camera", SENSOR_PARENT[setup]),
        Transform.from_matrix(mount, "target", MOUNT_PARENT[setup]),
        chain_of(chains, setup),  # the effector_in_base of these chains: the inversion is its own inverse
        camera,
        target,
    )


def synthetic_point_data(
    rig: Rig, noise: NoiseModel, rng, frames: int = 1, missing: float = 0.0, depth_m: float | None = None
) -> PointData:
    """Observations of ``rig``: true pixels plus noise (mean of ``frames``), robot readings with
    the reading error, a ``missing`` fraction of points dropped per view, and with ``depth_m``
    the points as a 3-D camera measures them (true point moved along its ray by that 1σ)."""
    poses, points = len(rig.effector_in_base), len(rig.target_points_m)
    in_camera = camera_points(rig.sensor.matrix, points_in_parent(rig.chain(), rig.mount.matrix, rig.target_points_m))
    sigma = np.sqrt(noise.pixel_px**2 / frames + noise.floor_px**2)
    pixels = project_px(rig.camera, in_camera) + rng.normal(size=(poses, points, 2)) * sigma
    dropped = rng.uniform(size=(poses, points)) < missing
    pixels[dropped] = np.nan
    measured = None
    if depth_m is not None:
        measured = in_camera * (1 + rng.normal(size=(poses, points, 1)) * depth_m / in_camera[..., 2:])
        measured[dropped] = np.nan
    return PointData(
        poses=np.arange(poses),
        effector_in_base=noisy_readings(rig.effector_in_base, noise, rng),
        pixels_px=pixels,
        frames=np.full(poses, frames),
        target_points_m=rig.target_points_m,
        setup=rig.setup,
        points_in_camera_m=measured,
    )


def affine_error_readings(effector_in_base, planted) -> np.ndarray:
    """(N, 4, 4) the readings of an arm whose positions err by the affine error ``planted`` (B, 3×3):
    those whose correction t + B (t − t̄) (`arm.ArmCorrection`, t̄ their mean) is the true position."""
    true = np.asarray(effector_in_base, float)
    centre = true[:, :3, 3].mean(axis=0)
    reported = true.copy()
    reported[:, :3, 3] = np.linalg.solve(np.eye(3) + planted, (true[:, :3, 3] + planted @ centre).T).T
    return reported


MOTIONS = ("translations", "one_axis", "little_rotation")


def restricted_rig(setup: str, rng, motion: str, poses: int = 12, degrees: float = 30.0, distance_m=0.8) -> Rig:
    """A rig of ``setup`` whose arm poses differ only by ``motion`` (`MOTIONS`), the degenerate
    pose sets of hand-eye calibration (Tsai and Lenz: rotations about two non-parallel axes are
    needed): ``translations`` (the target moved within ±5 cm, never turned), ``one_axis`` (also
    turned by up to ±``degrees`` about one axis through its centre) or ``little_rotation`` (turned
    about random axes by up to ``degrees``, which should be small). The first pose is one of
    `target_views`; the others move the target in the camera frame, so that the arm's motions
    (conjugate by the sensor) are of the same kind."""
    if motion not in MOTIONS:
        raise ValueError(f"motion must be one of {MOTIONS}, not {motion!r}")
    rig = random_rig(setup, rng, poses=1, distance_m=distance_m)
    first = np.linalg.inv(rig.sensor.matrix) @ rig.chain()[0] @ rig.mount.matrix  # target_in_camera
    centre = first[:3, :3] @ rig.target_points_m.mean(axis=0) + first[:3, 3]
    axis = Rotation.random(random_state=rng).apply([0.0, 0.0, 1.0])
    views = []
    while len(views) < poses:
        move = np.eye(4)
        if motion == "one_axis":
            move[:3, :3] = Rotation.from_rotvec(np.radians(rng.uniform(-degrees, degrees)) * axis).as_matrix()
        elif motion == "little_rotation":
            move[:3, :3] = Rotation.from_rotvec(np.radians(degrees) * rng.uniform(-1, 1, 3) / np.sqrt(3)).as_matrix()
        move[:3, 3] = centre - move[:3, :3] @ centre + rng.uniform(-0.05, 0.05, 3)
        view = move @ first
        pixels = project_px(rig.camera, points_in_parent(view[None], np.eye(4), rig.target_points_m)[0])
        if (pixels >= 0).all() and (pixels < [rig.camera.width, rig.camera.height]).all() and (view[2, 3] > 0.1):
            views.append(view)
    chains = rig.sensor.matrix @ np.stack(views) @ np.linalg.inv(rig.mount.matrix)
    return Rig(setup, rig.sensor, rig.mount, chain_of(chains, setup), rig.camera, rig.target_points_m)
