"""OpenCV's closed-form hand-eye solutions, both setups, side by side with the fits.

Each view's ``target_in_camera`` comes from `spotcal.core.pnp.solve_pnp` on that view's detected
points (a planar target: IPPE, else SQPNP; both refined by Levenberg–Marquardt). From those and the robot
readings, `cv2.calibrateHandEye` (Tsai, Park, Horaud, Andreff, Daniilidis) finds the sensor, the
mount then being the mean of what each view says it is, and `cv2.calibrateRobotWorldHandEye`
(Shah, Li) finds both at once. They need no start and no noise model, which makes them the
fits' candidate starts; none of them weighs what it solves for by the pixels it predicts.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from ..core.camera import Camera
from ..core.pnp import solve_pnp
from ..core.transforms import Transform
from .points import Estimate, PointData

HAND_EYE = {
    "hand_eye_tsai": cv2.CALIB_HAND_EYE_TSAI,
    "hand_eye_park": cv2.CALIB_HAND_EYE_PARK,
    "hand_eye_horaud": cv2.CALIB_HAND_EYE_HORAUD,
    "hand_eye_andreff": cv2.CALIB_HAND_EYE_ANDREFF,
    "hand_eye_daniilidis": cv2.CALIB_HAND_EYE_DANIILIDIS,
}
ROBOT_WORLD = {
    "robot_world_shah": cv2.CALIB_ROBOT_WORLD_HAND_EYE_SHAH,
    "robot_world_li": cv2.CALIB_ROBOT_WORLD_HAND_EYE_LI,
}
MIN_VIEW_POINTS = 4  # fewer leave a view's pose ambiguous (P3P has up to four)
MIN_VIEWS = 3  # two motions with non-parallel axes (OpenCV's minimum)
PLANAR_TOLERANCE = 1e-9  # smallest over largest singular value of the centred target points


def is_planar(target_points_m) -> bool:
    points = np.asarray(target_points_m, float)
    singular = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    return bool(singular[-1] <= PLANAR_TOLERANCE * singular[0])


def view_poses(data: PointData, camera: Camera) -> np.ndarray:
    """(N, 4, 4) each view's target_in_camera from its own detected points; NaN where it has too few."""
    planar = is_planar(data.target_points_m)
    out = np.full((len(data), 4, 4), np.nan)
    for i, seen in enumerate(data.seen):
        if seen.sum() >= MIN_VIEW_POINTS:
            out[i] = _pnp(data.target_points_m[seen], data.pixels_px[i, seen], camera, planar)
    return out


def _pnp(points_m, pixels_px, camera: Camera, planar: bool) -> np.ndarray:
    try:
        return solve_pnp(points_m, pixels_px, camera, "ippe" if planar else "sqpnp", "target").matrix
    except ValueError:  # no pose found
        return np.full((4, 4), np.nan)


def _rigid(rotation, translation) -> np.ndarray:
    """4x4 of a solver's rotation (made exactly orthonormal) and translation."""
    u, _, vt = np.linalg.svd(np.asarray(rotation, float))
    out = np.eye(4)
    out[:3, :3] = u @ np.diag([1, 1, np.linalg.det(u @ vt)]) @ vt
    out[:3, 3] = np.asarray(translation, float).ravel()
    return out


def _parts(matrices) -> tuple[list, list]:
    return [m[:3, :3] for m in matrices], [m[:3, 3].reshape(3, 1) for m in matrices]


# OpenCV's names on our chain, for both setups, in this one place. A view gives
# target_in_camera_i = sensor⁻¹ · chain_i · mount (`spotcal.calibrate.points`), chain_i the robot
# transform from the mount's parent to the sensor's: effector_in_base (eye-to-hand) or
# base_in_effector (eye-in-hand).
# * calibrateHandEye solves gripper2base_i · cam2gripper · target2cam_i = constant. Passing
#   gripper2base = chain_i⁻¹ and target2cam = target_in_camera_i makes the constant the mount and
#   cam2gripper the sensor: eye-in-hand that is OpenCV's own case (chain⁻¹ = effector_in_base,
#   out comes camera_in_effector); eye-to-hand it is OpenCV's documented inversion
#   (base_in_effector in, camera_in_base out).
# * calibrateRobotWorldHandEye solves world2cam_i · base2world = gripper2cam · base2gripper_i.
#   Passing world2cam = target_in_camera_i and base2gripper = chain_i gives base2world = mount⁻¹
#   and gripper2cam = sensor⁻¹.
def hand_eye(chain, target_in_camera, method: int) -> np.ndarray:
    """The sensor pose (4x4) from views' target_in_camera (N, 4, 4) and their chains (N, 4, 4)."""
    rotation, translation = cv2.calibrateHandEye(
        *_parts(np.linalg.inv(chain)), *_parts(np.asarray(target_in_camera)), method=method
    )
    return _rigid(rotation, translation)


def robot_world_hand_eye(chain, target_in_camera, method: int) -> tuple[np.ndarray, np.ndarray]:
    """(sensor, mount) 4x4 from views' target_in_camera and chains (N, 4, 4)."""
    r_bw, t_bw, r_gc, t_gc = cv2.calibrateRobotWorldHandEye(
        *_parts(np.asarray(target_in_camera)), *_parts(np.asarray(chain)), method=method
    )
    return np.linalg.inv(_rigid(r_gc, t_gc)), np.linalg.inv(_rigid(r_bw, t_bw))


def mean_mount(chain, sensor, target_in_camera) -> np.ndarray:
    """The mount each view implies, chain_i⁻¹ · sensor · target_in_camera_i, averaged: chordal mean
    rotation, mean translation."""
    each = np.linalg.inv(chain) @ np.asarray(sensor) @ np.asarray(target_in_camera)
    out = np.eye(4)
    out[:3, :3] = Rotation.from_matrix(each[:, :3, :3]).mean().as_matrix()
    out[:3, 3] = each[:, :3, 3].mean(axis=0)
    return out


def closed_forms(
    data: PointData, camera: Camera, mount: Transform | None = None, views=None, names=(*HAND_EYE, *ROBOT_WORLD)
) -> dict[str, Estimate]:
    """Every closed form of ``names`` that solves on ``data``'s views (``views``: their
    `view_poses`, if known), by name; a known ``mount`` replaces the one a method finds. Empty
    with fewer than `MIN_VIEWS` usable views; a method OpenCV fails on, or that returns no finite
    pose, is left out."""
    views = view_poses(data, camera) if views is None else np.asarray(views)
    usable = np.isfinite(views).all(axis=(1, 2))
    if usable.sum() < MIN_VIEWS:
        return {}
    chain, seen, poses = data.chain[usable], views[usable], data.poses[usable].tolist()
    found = {}
    for name in names:
        if name in HAND_EYE:
            found[name] = _solved(lambda m=HAND_EYE[name]: _with_mean_mount(chain, seen, m))
        else:
            found[name] = _solved(lambda m=ROBOT_WORLD[name]: robot_world_hand_eye(chain, seen, m))
    sensor_frames, mount_frames = data.sensor_frames, data.mount_frames
    return {
        name: Estimate(
            name,
            Transform.from_matrix(pair[0], *sensor_frames),
            mount if mount is not None else Transform.from_matrix(pair[1], *mount_frames),
            poses,
        )
        for name, pair in found.items()
        if pair is not None
    }


def _with_mean_mount(chain, target_in_camera, method: int) -> tuple[np.ndarray, np.ndarray]:
    sensor = hand_eye(chain, target_in_camera, method)
    return sensor, mean_mount(chain, sensor, target_in_camera)


def _solved(solve) -> tuple[np.ndarray, np.ndarray] | None:
    """A solver's (sensor, mount), or None where it fails: OpenCV raises, or returns NaN, which
    `_rigid`'s SVD then refuses (readings that contradict the images, e.g. w-first quaternions)."""
    try:
        pair = solve()
    except (cv2.error, np.linalg.LinAlgError):
        return None
    return pair if all(np.isfinite(m).all() for m in pair) else None
