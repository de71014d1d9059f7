"""The thesis's three calibration methods (§4.1).

1. pose-based: per-pose ``plate_in_camera`` from PnP on the four dots against the robot's
   ``plate_in_base`` (rejected by the thesis: the small plate makes per-pose PnP imprecise);
2. point pairs: plate centres in both frames, closed-form Kabsch/Umeyama (the thesis used a
   multi-start search);
3. plate centres in the base frame + their pixels → PnP → ``camera_in_base`` (the thesis's
   choice), recomputed after every stored pose from the 4th on.

`centred_start` is method 3 on every detected pose and, from it, the dots moved from their
images' centroids to the images of their centres: the data every method is run on.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from ..calibrate.checks import MIN_POSES
from ..calibrate.closed_forms import robot_world_hand_eye
from ..calibrate.observations import PoseData
from ..calibrate.points import Estimate
from ..calibrate.refine import centred_on_dots
from ..core.camera import Camera
from ..core.pnp import solve_pnp
from ..core.transforms import Transform
from ..session.model import Session


def centres_in_base(data: PoseData, plate_in_effector: Transform) -> np.ndarray:
    """(N, 3) plate centres in the base frame: effector_in_base · plate_in_effector (metres)."""
    return (data.effector_in_base @ plate_in_effector.matrix)[:, :3, 3]


def solve_centres_pnp(points_in_base_m, pixels, camera: Camera) -> Transform:
    """PnP on plate centres: SQPNP (valid from 3 points) then LM refinement, as the thesis's DLT+iterative.

    The one place OpenCV's base-frame PnP result (``base_in_camera``) is turned into ``camera_in_base``.
    """
    return solve_pnp(points_in_base_m, pixels, camera, "sqpnp", "base").inverse()


def method3_centres_pnp(data: PoseData, camera: Camera, plate_in_effector: Transform) -> Estimate:
    camera_in_base = solve_centres_pnp(centres_in_base(data, plate_in_effector), data.centre_px, camera)
    return Estimate("method3_centres_pnp", camera_in_base, plate_in_effector, data.poses.tolist())


def incremental(data: PoseData, camera: Camera, plate_in_effector: Transform) -> list[Estimate]:
    """Method 3 after every stored pose from the 4th on (§4.2): one estimate per step."""
    return [
        method3_centres_pnp(data.subset(np.arange(k)), camera, plate_in_effector)
        for k in range(MIN_POSES, len(data) + 1)
    ]


def plates_in_camera(data: PoseData, camera: Camera, dots_in_plate_m) -> list[Transform]:
    """Per-pose PnP on the four dots (planar: IPPE)."""
    return [solve_pnp(dots_in_plate_m, pixels, camera, "ippe", "plate", refine=False) for pixels in data.dots_px]


def method1_pose_based(
    data: PoseData, camera: Camera, dots_in_plate_m, plate_in_effector: Transform, estimate_plate: bool
) -> Estimate:
    """Pose-based. With a known plate each pose gives plate_in_base · plate_in_camera⁻¹ and the
    estimate is their chordal rotation mean and mean translation; otherwise OpenCV's
    robot-world/hand-eye solver (AX = ZB, Shah's method) estimates ``plate_in_effector`` too."""
    in_camera = plates_in_camera(data, camera, dots_in_plate_m)
    if estimate_plate:
        chain, target_in_camera = data.effector_in_base, np.stack([t.matrix for t in in_camera])
        sensor, mount = robot_world_hand_eye(chain, target_in_camera, cv2.CALIB_ROBOT_WORLD_HAND_EYE_SHAH)
        camera_in_base = Transform.from_matrix(sensor, "camera", "base")
        plate_in_effector = Transform.from_matrix(mount, "plate", "effector")
    else:
        plate_in_base = [data.effector(i) @ plate_in_effector for i in range(len(data))]
        rotations = Rotation.from_matrix([(b @ c.inverse()).rotation for b, c in zip(plate_in_base, in_camera)])
        rotation = rotations.mean().as_matrix()
        translation = np.mean(
            [b.translation_m - rotation @ c.translation_m for b, c in zip(plate_in_base, in_camera)], axis=0
        )
        camera_in_base = Transform.from_rotation_translation(rotation, translation, "camera", "base")
    return Estimate("method1_pose_based", camera_in_base, plate_in_effector, data.poses.tolist())


def method2_point_pairs(data: PoseData, plate_in_effector: Transform) -> Estimate:
    """Closed-form rigid fit (Kabsch via scipy's align_vectors) of localised centres onto robot centres."""
    have = np.all(np.isfinite(data.centre_in_camera_m), axis=1)
    if have.sum() < 3:
        raise ValueError("point pairs need at least 3 poses with localised centres")
    in_camera = data.centre_in_camera_m[have]
    in_base = centres_in_base(data, plate_in_effector)[have]
    rotation, _ = Rotation.align_vectors(in_base - in_base.mean(0), in_camera - in_camera.mean(0))
    translation = in_base.mean(0) - rotation.apply(in_camera.mean(0))
    camera_in_base = Transform.from_rotation_translation(rotation.as_matrix(), translation, "camera", "base")
    return Estimate("method2_point_pairs", camera_in_base, plate_in_effector, data.poses[have].tolist())


def centred_start(session: Session, data: PoseData) -> tuple[Estimate, PoseData, float]:
    """Method 3 on all detected poses, and from it the detected dots moved to the images of their
    centres (`refine.centred_on_dots`) with the dot radius (m): what every fit starts from."""
    start = method3_centres_pnp(data, session.camera, session.plate.in_effector)
    centred, radius_m = centred_on_dots(
        data,
        session.camera,
        session.plate.dots_in_plate_m,
        start.sensor,
        session.plate.in_effector,
        data.sizes_px,
    )
    return start, centred, radius_m


def thesis_methods(data: PoseData, session: Session, estimate_plate: bool) -> list[Estimate]:
    """Methods 1 and 3 on ``data`` (the poses a calibration kept, centred by `centred_start`), and
    method 2 where at least 3 of them have a localised centre."""
    plate, camera = session.plate, session.camera
    found = [
        method1_pose_based(data, camera, plate.dots_in_plate_m, plate.in_effector, estimate_plate),
        method3_centres_pnp(data, camera, plate.in_effector),
    ]
    if np.isfinite(data.centre_in_camera_m).all(axis=1).sum() >= 3:
        found.append(method2_point_pairs(data, plate.in_effector))
    return found
