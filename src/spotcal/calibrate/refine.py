"""All four dots of every pose (4N points): Levenberg–Marquardt on the reprojection error.

The model maps each dot through the robot reading and ``plate_in_effector`` into the base frame,
then through ``camera_in_base`` and the camera's distortion model into distorted pixels, where the
detector measured it. The parameters are local corrections around a reference pose:
``x = (rotation vector in base, rad; camera position shift in base, m)`` for ``camera_in_base``,
followed, when ``plate_in_effector`` is estimated jointly, by the same six for
``plate_in_effector`` (rotation vector in effector, rad; plate origin shift in effector, m).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import approx_fprime, least_squares
from scipy.spatial.transform import Rotation

from ..core.camera import Camera, project_px
from ..core.transforms import Transform
from .observations import PoseData

JACOBIAN_STEP = 1e-7  # rad / m: well above rounding, far below any real correction
SMALL_RADIUS_M = 1e-3  # a disc this small images to an area ∝ radius² to ~1e-4


def perturbed(matrix, x6) -> np.ndarray:
    """``matrix`` with its rotation turned by rotvec x6[:3] (in the parent frame) and shifted by x6[3:]."""
    out = np.array(matrix, dtype=float)
    out[:3, :3] = Rotation.from_rotvec(x6[:3]).as_matrix() @ out[:3, :3]
    out[:3, 3] = out[:3, 3] + x6[3:]
    return out


def local_error(estimate: Transform, reference: Transform) -> np.ndarray:
    """The x6 with ``perturbed(reference, x6) == estimate``: (rotation rad, translation m)."""
    rotation = Rotation.from_matrix(estimate.rotation @ reference.rotation.T).as_rotvec()
    return np.concatenate([rotation, estimate.translation_m - reference.translation_m])


def dots_in_base(effector_in_base, plate_in_effector, dots_in_plate_m) -> np.ndarray:
    """(N, 4, 3) dot positions in the base frame, metres."""
    plate_in_base = np.asarray(effector_in_base) @ np.asarray(plate_in_effector)
    return np.einsum("nij,kj->nki", plate_in_base[:, :3, :3], dots_in_plate_m) + plate_in_base[:, None, :3, 3]


def project(camera_in_base, points_in_base_m, camera: Camera) -> np.ndarray:
    """Distorted pixel positions (..., 2) of base-frame points seen by the camera at ``camera_in_base``."""
    points = np.asarray(points_in_base_m, float)
    base_in_camera = np.linalg.inv(camera_in_base)
    in_camera = points.reshape(-1, 3) @ base_in_camera[:3, :3].T + base_in_camera[:3, 3]
    return project_px(camera, in_camera).reshape(*points.shape[:-1], 2)


def _disc_quadrature(rings: int = 8, spokes: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """Nodes (M, 2) on the unit disc and their area weights (M,), summing to π: Gauss–Legendre in
    the radius, uniform in the angle (both converge fast on the smooth projection)."""
    x, w = np.polynomial.legendre.leggauss(rings)
    r, wr = (x + 1) / 2, w / 2
    t = (np.arange(spokes) + 0.5) / spokes * 2 * np.pi
    rr, tt = (a.ravel() for a in np.meshgrid(r, t))
    weights = np.meshgrid(wr * r, t)[0].ravel() * (2 * np.pi / spokes)
    return np.stack([rr * np.cos(tt), rr * np.sin(tt)], axis=1), weights


def dot_images(plate_in_camera, camera: Camera, dots_in_plate_m, radius_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Centroid of each dot's image minus the image of its centre (N, K, 2, px), and the image areas (N, K, px²).

    A disc seen obliquely and through the lens does not image its centre at its image's centroid
    (the nearer half looks larger): ~0.005–0.05 px for 1.5 cm dots at 1.2–0.4 m, a per-pose bias
    that frames do not average away. ``plate_in_camera`` (N, 4, 4); dots are discs of ``radius_m``
    in the plate's z = 0 plane. Areas let a radius be recovered from measured region sizes.
    """
    nodes, weights = _disc_quadrature()
    step = 1e-6 * radius_m
    centres = np.asarray(dots_in_plate_m, float)[:, None, :2]
    offsets = [np.zeros(2), [step, 0.0], [0.0, step]]
    planar = np.stack([centres + radius_m * nodes + o for o in offsets])  # (3, K, M, 2)
    points = np.concatenate([planar, np.zeros((*planar.shape[:-1], 1))], axis=-1)
    pose = np.asarray(plate_in_camera, float)
    in_camera = np.einsum("nij,skmj->nskmi", pose[:, :3, :3], points) + pose[:, None, None, None, :3, 3]
    px = project_px(camera, in_camera)
    du, dv = (px[:, 1] - px[:, 0]) / step, (px[:, 2] - px[:, 0]) / step
    area = np.abs(du[..., 0] * dv[..., 1] - du[..., 1] * dv[..., 0]) * weights * radius_m**2  # (N, K, M)
    centroid = np.einsum("nkm,nkmc->nkc", area, px[:, 0]) / area.sum(axis=-1)[..., None]
    centre_in_camera = np.einsum("nij,kj->nki", pose[:, :3, :3], dots_in_plate_m) + pose[:, None, :3, 3]
    return centroid - project_px(camera, centre_in_camera), area.sum(axis=-1)


def plates_in_camera(data: PoseData, camera_in_base: Transform, plate_in_effector: Transform) -> np.ndarray:
    """(N, 4, 4) each pose's plate in the camera frame, as the robot reading and the estimates put it."""
    return np.linalg.inv(camera_in_base.matrix) @ data.effector_in_base @ plate_in_effector.matrix


def centred_on_dots(
    data: PoseData, camera: Camera, dots_in_plate_m, camera_in_base: Transform, plate_in_effector: Transform, sizes_px
) -> tuple[PoseData, float]:
    """``data`` with each detected dot moved from its image's centroid to the image of its centre,
    and the dot radius (m) this used, recovered from the region sizes (N, K, px², per pose mean).

    The move depends on the plate's pose only through the geometry, so the rough pose of a first
    estimate gives it to well below detection noise; the radius follows from the sizes because a
    thresholded region covers the dot's image area to ~1 % (the move scales with radius²).
    """
    pose = plates_in_camera(data, camera_in_base, plate_in_effector)
    _, small_area = dot_images(pose, camera, dots_in_plate_m, SMALL_RADIUS_M)
    radius_m = SMALL_RADIUS_M * float(np.sqrt(np.median(np.asarray(sizes_px, float) / small_area)))
    offsets, _ = dot_images(pose, camera, dots_in_plate_m, radius_m)
    return replace(data, dots_px=data.dots_px - offsets), radius_m


@dataclass(frozen=True)
class Fit:
    camera_in_base: Transform
    plate_in_effector: Transform
    residuals_px: np.ndarray  # (N, 4, 2) measured minus modelled
    weighted_residuals: np.ndarray  # (N, 8) whitened per pose (= residuals when unweighted)
    weighted_jacobian: np.ndarray | None  # (8N, p) of the whitened model at the solution, local parameters
    estimate_plate: bool
    weights: np.ndarray | None = None  # (N, 8, 8) per-pose whitening, None for plain least squares

    @property
    def rms_px(self) -> float:
        return float(np.sqrt(np.mean(self.residuals_px**2)))

    @property
    def pose_rms_px(self) -> np.ndarray:
        return np.sqrt(np.mean(self.residuals_px**2, axis=(1, 2)))


class Model:
    """Modelled dot pixels of ``data`` as a function of the local parameters around a reference."""

    def __init__(
        self,
        data: PoseData,
        camera: Camera,
        dots_in_plate_m,
        camera_in_base: Transform,
        plate_in_effector: Transform,
        estimate_plate: bool,
    ):
        self.data, self.camera, self.dots = data, camera, np.asarray(dots_in_plate_m, float)
        self.camera_ref, self.plate_ref = camera_in_base, plate_in_effector
        self.estimate_plate = estimate_plate

    @property
    def size(self) -> int:
        return 12 if self.estimate_plate else 6

    def transforms(self, x) -> tuple[Transform, Transform]:
        camera = Transform.from_matrix(perturbed(self.camera_ref.matrix, x[:6]), "camera", "base")
        plate = self.plate_ref
        if self.estimate_plate:
            plate = Transform.from_matrix(perturbed(self.plate_ref.matrix, x[6:12]), "plate", "effector")
        return camera, plate

    def pixels(self, x) -> np.ndarray:
        camera = perturbed(self.camera_ref.matrix, x[:6])
        plate = perturbed(self.plate_ref.matrix, x[6:12]) if self.estimate_plate else self.plate_ref.matrix
        return project(camera, dots_in_base(self.data.effector_in_base, plate, self.dots), self.camera)

    def residuals(self, x) -> np.ndarray:
        return (self.data.dots_px - self.pixels(x)).reshape(-1, 8)

    def jacobian(self, x) -> np.ndarray:
        return approx_fprime(np.asarray(x, float), lambda y: self.pixels(y).ravel(), JACOBIAN_STEP)


def _whiten(weights, per_pose) -> np.ndarray:
    """Apply each pose's (8, 8) whitening to its rows of ``per_pose`` (N, 8) or (N, 8, p)."""
    if weights is None:
        return per_pose
    return np.einsum("nij,nj...->ni...", weights, per_pose)


def refine(
    data: PoseData,
    camera: Camera,
    dots_in_plate_m,
    camera_in_base: Transform,
    plate_in_effector: Transform,
    estimate_plate: bool = False,
    loss: str = "linear",
    scale_px: float = 1.0,
    weights=None,
    jacobian: bool = True,
) -> Fit:
    """Least-squares (``loss='linear'``: Levenberg–Marquardt) fit starting from the given poses.

    ``weights`` (N, 8, 8) whiten each pose's residuals (see `spotcal.calibrate.weighting`). A
    second, re-centred solve makes the reported Jacobian that of the local parameters at the
    solution itself, so its components are rotations/shifts about the estimate.
    """
    model = Model(data, camera, dots_in_plate_m, camera_in_base, plate_in_effector, estimate_plate)
    for _ in range(2 if jacobian else 1):
        solution = least_squares(
            lambda x, model=model: _whiten(weights, model.residuals(x)).ravel(),
            np.zeros(model.size),
            method="lm" if loss == "linear" else "trf",
            loss=loss,
            f_scale=scale_px,
            x_scale=1e-3,
        )
        cam, plate = model.transforms(solution.x)
        model = Model(data, camera, dots_in_plate_m, cam, plate, estimate_plate)
    zero = np.zeros(model.size)
    residuals = model.residuals(zero)
    weighted_jacobian = None
    if jacobian:
        weighted_jacobian = _whiten(weights, model.jacobian(zero).reshape(len(data), 8, -1)).reshape(8 * len(data), -1)
    return Fit(
        cam, plate, residuals.reshape(-1, 4, 2), _whiten(weights, residuals), weighted_jacobian, estimate_plate, weights
    )
