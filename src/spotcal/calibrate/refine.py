"""All points of every pose: Levenberg–Marquardt on the reprojection error (and, where a 3-D camera
measured the points, their depth), for both setups (`spotcal.calibrate.points`).

The model maps each target point through the mount, the robot reading (the pose's chain) and the
sensor pose into the camera, then through the camera's distortion model into distorted pixels,
where the detector measured it. The parameters are local corrections around a reference pose:
``x = (rotation vector in the sensor's parent frame, rad; camera position shift there, m)`` for
the sensor (``camera_in_base`` or ``camera_in_effector``), followed, when the mount is estimated
jointly, by the same six for the mount (``target_in_effector`` or ``target_in_base``: rotation
vector in its parent frame, rad; target origin shift there, m).

A pose's residual block is its observed coordinates: u, v of each detected point, then, with
``depth``, the camera-frame z of each point the 3-D camera measured. Missing entries are zero in
both the residuals and the Jacobians, so they drop out of every sum; `Fit.mask` says which are real.
The centroid-to-centre correction of targets whose points are centroids of thresholded discs (the
four-dot plate: `centred_on_discs` for any `PointData`, `centred_on_dots` for the thesis's
`PoseData`) lives here too.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from ..core.camera import Camera, project_px, project_px_jacobian
from ..core.transforms import Transform, rotvec_to_matrix
from .observations import PoseData
from .points import PointData, chain_of

JACOBIAN_STEP = 1e-7  # rad / m: well above rounding, far below any real correction
CURVATURE_STEP = 1e-5  # rad / m: the Jacobian's change, over an arm model's forward-difference noise
NEWTON_MOVE = 3e-5  # rad / m: a Newton step this long errs by ~1e-8 (`Linearised`)
NEWTON_DONE = 1e-9  # rad / m: a continued Newton step this short ends the refit
NEWTON_STEPS = 4  # continued Newton steps before Levenberg–Marquardt finishes a refit
SMALL_RADIUS_M = 1e-3  # a disc this small images to an area ∝ radius² to ~1e-4
PIXEL, DEPTH = 0, 1  # kinds of residual rows


def perturbed(matrix, x6) -> np.ndarray:
    """``matrix`` with its rotation turned by rotvec x6[:3] (in the parent frame) and shifted by x6[3:]."""
    out = np.array(matrix, dtype=float)
    out[:3, :3] = rotvec_to_matrix(x6[:3]) @ out[:3, :3]
    out[:3, 3] = out[:3, 3] + x6[3:]
    return out


def local_error(estimate: Transform, reference: Transform) -> np.ndarray:
    """The x6 with ``perturbed(reference, x6) == estimate``: (rotation rad, translation m)."""
    rotation = Rotation.from_matrix(estimate.rotation @ reference.rotation.T).as_rotvec()
    return np.concatenate([rotation, estimate.translation_m - reference.translation_m])


def points_in_parent(chain, mount, points_m) -> np.ndarray:
    """(N, M, 3) target points in the sensor's parent frame: chain_i · mount · p (metres)."""
    placed = np.asarray(chain) @ np.asarray(mount)
    return np.swapaxes(placed[:, :3, :3] @ np.asarray(points_m, float).T, 1, 2) + placed[:, None, :3, 3]


def camera_points(sensor, points_in_parent_m) -> np.ndarray:
    """Points (..., 3) of the sensor's parent frame in the camera frame (``sensor``: camera pose, 4x4)."""
    points = np.asarray(points_in_parent_m, float)
    parent_in_camera = np.linalg.inv(sensor)
    return (points.reshape(-1, 3) @ parent_in_camera[:3, :3].T + parent_in_camera[:3, 3]).reshape(points.shape)


def project(sensor, points_in_parent_m, camera: Camera) -> np.ndarray:
    """Distorted pixel positions (..., 2) of the sensor's parent-frame points seen by the camera at ``sensor``."""
    points = np.asarray(points_in_parent_m, float)
    return project_px(camera, camera_points(sensor, points)).reshape(*points.shape[:-1], 2)


def rows(data: PointData, depth: bool) -> tuple[np.ndarray, np.ndarray]:
    """(N, D) which residual rows are observed and (D,) their kind (`PIXEL` or `DEPTH`): u, v per
    point, then z per point with ``depth``."""
    mask = np.repeat(data.seen, 2, axis=1)
    kinds = np.full(2 * data.points, PIXEL)
    if depth:
        mask = np.concatenate([mask, data.located], axis=1)
        kinds = np.r_[kinds, np.full(data.points, DEPTH)]
    return mask, kinds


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
    radius_m = disc_radius_m(pose, camera, dots_in_plate_m, sizes_px)
    offsets, _ = dot_images(pose, camera, dots_in_plate_m, radius_m)
    return replace(data, dots_px=data.dots_px - offsets), radius_m


def disc_radius_m(target_in_camera, camera: Camera, centres_m, areas_px) -> float:
    """The radius (m) of discs about ``centres_m`` (K, 3, the target's z = 0 plane) whose images at
    ``target_in_camera`` (N, 4, 4) have the region areas ``areas_px`` (N, K, px²; NaN where unseen):
    the median over the seen of sqrt(area / the area a small disc images to), since the image area
    goes with radius² (and a thresholded region covers a dot's image area to ~1 %)."""
    _, small_area = dot_images(target_in_camera, camera, centres_m, SMALL_RADIUS_M)
    ratio = np.asarray(areas_px, float) / small_area
    return SMALL_RADIUS_M * float(np.sqrt(np.median(ratio[np.isfinite(ratio)])))


def centred_on_discs(
    data: PointData, camera: Camera, sensor: Transform, mount: Transform, radius_m: float | None = None
) -> tuple[PointData, float]:
    """``data`` (target points: disc centres in the target's z = 0 plane, either setup) with each
    detected point moved from its disc image's centroid to the image of its centre, at the target
    poses ``sensor⁻¹ · chain_i · mount`` of an estimate; and the disc radius (m) this used:
    ``radius_m`` where given, else recovered from ``data.areas_px`` (`disc_radius_m`).

    The move depends on the target's pose only through the geometry, so a first estimate's rough
    pose gives it to well below detection noise (docs/calibration.md, "Centroid versus centre").
    """
    pose = np.linalg.inv(sensor.matrix) @ data.chain @ mount.matrix
    if radius_m is None:
        if data.areas_px is None:
            raise ValueError("the disc radius is needed: give radius_m or data with areas_px")
        radius_m = disc_radius_m(pose, camera, data.target_points_m, data.areas_px)
    offsets, _ = dot_images(pose, camera, data.target_points_m, radius_m)
    return replace(data, pixels_px=data.pixels_px - offsets), radius_m


@dataclass(frozen=True)
class Fit:
    sensor: Transform  # camera_in_base (eye-to-hand) or camera_in_effector (eye-in-hand)
    mount: Transform  # target_in_effector or target_in_base
    residuals: np.ndarray  # (N, D) measured minus modelled (`rows`), 0 where not observed
    mask: np.ndarray  # (N, D) which residuals are observed
    weighted_residuals: np.ndarray  # (N, D) whitened per pose (= residuals when unweighted)
    weighted_jacobian: np.ndarray | None  # (N, D, p) of the whitened model at the solution, local parameters
    estimate_mount: bool
    depth: bool  # whether the rows after the pixels are depths (m)
    weights: object = None  # `weighting.Whitening` of each pose, None for plain least squares
    arm: object = None  # the fitted `arm.ArmCorrection` (its parameters follow the sensor's and mount's), None: plain

    @property
    def points(self) -> int:
        return self.residuals.shape[1] // (3 if self.depth else 2)

    @property
    def residuals_px(self) -> np.ndarray:
        """(N, M, 2) pixel residuals, NaN where the point was not detected."""
        pixels = np.where(self.mask, self.residuals, np.nan)[:, : 2 * self.points]
        return pixels.reshape(len(pixels), self.points, 2)

    @property
    def rms_px(self) -> float:
        pixels = self.residuals_px
        return float(np.sqrt(np.mean(pixels[np.isfinite(pixels)] ** 2)))

    @property
    def pose_rms_px(self) -> np.ndarray:
        pixels = self.residuals_px
        return np.sqrt(np.nansum(pixels**2, axis=(1, 2)) / np.isfinite(pixels).sum(axis=(1, 2)))


class Model:
    """The observed quantities of ``data`` as a function of the local parameters around a reference."""

    def __init__(
        self,
        data: PointData,
        camera: Camera,
        sensor: Transform,
        mount: Transform,
        estimate_mount: bool,
        depth: bool = False,
        arm=None,
    ):
        self.data, self.camera = data, camera
        self.sensor_ref, self.mount_ref = sensor, mount
        self.sensor_ref_matrix, self.mount_ref_matrix = sensor.matrix, mount.matrix
        self.estimate_mount, self.depth = estimate_mount, depth
        self.arm = arm  # `arm.ArmCorrection` whose values the parameters after the mount's correct, or None
        self.chain = data.chain
        self.mask, self.kinds = rows(data, depth)
        measured = [data.pixels_px.reshape(len(data), -1)]
        if depth:
            measured.append(data.points_in_camera_m[..., 2])
        self.measured = np.where(self.mask, np.concatenate(measured, axis=1), 0.0)
        # a mount held fixed puts the points in the sensor's parent frame once, not at every evaluation
        self.fixed_in_parent = (
            None
            if estimate_mount or arm is not None
            else points_in_parent(self.chain, self.mount_ref_matrix, data.target_points_m)
        )

    @property
    def poses_size(self) -> int:
        """Parameters of the sensor and the mount (the arm's follow)."""
        return 12 if self.estimate_mount else 6

    @property
    def size(self) -> int:
        return self.poses_size + (0 if self.arm is None else self.arm.size)

    def correction(self, x):
        """The `arm.ArmCorrection` at parameters ``x`` (None without an arm model)."""
        return None if self.arm is None else self.arm.moved(x[self.poses_size :])

    def matrices(self, x) -> tuple[np.ndarray, np.ndarray]:
        sensor = perturbed(self.sensor_ref_matrix, x[:6])
        mount = perturbed(self.mount_ref_matrix, x[6:12]) if self.estimate_mount else self.mount_ref_matrix
        return sensor, mount

    def transforms(self, x) -> tuple[Transform, Transform]:
        sensor, mount = self.matrices(x)
        return (
            Transform.from_matrix(sensor, self.sensor_ref.child, self.sensor_ref.parent),
            Transform.from_matrix(mount, self.mount_ref.child, self.mount_ref.parent),
        )

    def observables(self, points_in_camera_m) -> np.ndarray:
        """(N, D) what the rows measure of camera-frame points (N, M, 3): pixels, then depths; 0 where unobserved."""
        values = project_px(self.camera, points_in_camera_m).reshape(len(self.data), -1)
        if self.depth:
            values = np.concatenate([values, points_in_camera_m[..., 2]], axis=1)
        return np.where(self.mask, values, 0.0)

    def placed(self, x) -> tuple[np.ndarray, np.ndarray]:
        """The chain (N, 4, 4) and the target points (M, 3, m) at ``x``: as read, or as the arm model corrects them."""
        if self.arm is None:
            return self.chain, self.data.target_points_m
        arm = self.correction(x)
        return chain_of(arm.readings(self.data), self.data.setup), arm.target_points(self.data.target_points_m)

    def values(self, x) -> np.ndarray:
        sensor, mount = self.matrices(x)
        in_parent = self.fixed_in_parent
        if in_parent is None:
            in_parent = self.in_parent(x, mount)
        return self.observables(camera_points(sensor, in_parent))

    def in_parent(self, x, mount) -> np.ndarray:
        """(N, M, 3) the target points in the sensor's parent frame at ``x`` with the ``mount`` (4x4) given."""
        chain, target = self.placed(x)
        return points_in_parent(chain, mount, target)

    def residuals(self, x) -> np.ndarray:
        return self.measured - self.values(x)

    def jacobian(self, x) -> np.ndarray:
        """(N, D, p) of the observed values by the chain rule. A point at q in the sensor's parent
        frame is seen at c = Rₛᵀ (q − tₛ); with Rₛ = exp(ω_s) Rₛ₀, tₛ = tₛ₀ + δ_s, and q = chain ·
        (exp(ω_m) R_m₀ p + t_m), an observation o(c) moves by (∂o/∂q)[q − tₛ]× J(ω_s) dω_s − (∂o/∂q) dδ_s
        and, through the chain's rotation C, (∂o/∂q) C (−[R_m p]× J(ω_m) dω_m + dδ_m); ∂o/∂q = (∂o/∂c) Rₛᵀ,
        ∂o/∂c the lens's (`core.camera.project_px_jacobian`), J the left Jacobian of exp (pin.Jexp3ᵀ),
        a row vector a times [v]× being (a × v)ᵀ. An arm model's columns: (∂o/∂q) times q's forward
        differences (any model that corrects the readings or the target points, `placed`)."""
        x = np.asarray(x, float)
        sensor, mount = self.matrices(x)
        chain, target = self.placed(x)
        turned = target @ mount[:3, :3].T  # (M, 3) R_m p
        in_parent = points_in_parent(chain, mount, target)
        from_sensor = in_parent - sensor[:3, 3]
        _, pixels = project_px_jacobian(self.camera, from_sensor @ sensor[:3, :3])  # (N, M, 2, 3) ∂o/∂c
        if self.depth:  # the depth is c's z
            pixels = np.concatenate([pixels, np.broadcast_to([[0.0, 0.0, 1.0]], (*pixels.shape[:2], 1, 3))], axis=2)
        along = pixels @ sensor[:3, :3].T  # ∂o/∂q
        blocks = [np.cross(along, from_sensor[:, :, None]) @ pin.Jexp3(x[:3]).T, -along]
        if self.estimate_mount:
            through = along @ chain[:, None, :3, :3]
            blocks += [np.cross(turned[:, None], through) @ pin.Jexp3(x[6:9]).T, through]
        if self.arm is not None:
            steps = x + JACOBIAN_STEP * np.eye(self.size)[self.poses_size :]
            moved = np.stack([self.in_parent(step, mount) for step in steps], axis=-1)
            blocks.append(along @ ((moved - in_parent[..., None]) / JACOBIAN_STEP))
        every = np.concatenate(blocks, axis=-1)  # (N, M, 2 or 3, p)
        rows = [every[:, :, :2].reshape(len(every), -1, self.size)]
        if self.depth:
            rows.append(every[:, :, 2])
        return np.where(self.mask[..., None], np.concatenate(rows, axis=1), 0.0)


@dataclass(frozen=True)
class Linearised:
    """A fit's (weighted) least squares expanded to second order at its solution, pose by pose: the
    sensor's, the mount's and an arm model's parameters are shared and each pose adds its own
    block, so the fit redone on some of the poses, or on poses counted several times (a bootstrap
    resample), is one Newton step from the solution, x = (Σ c_i H_i)⁻¹ Σ c_i J_iᵀr_i: O(p³) instead
    of Levenberg–Marquardt's evaluations of every pose. H_i = J_iᵀJ_i − Σ_k r_ik ∇²v_ik, the
    residuals' curvature included (one Gauss–Newton step errs by ~1e-3 of the move). The step errs
    by about the move squared (3x on a simulated rig: 1.4e-6 for a move of 7e-4 rad), so a refit
    (`refit`) that moves by more than `NEWTON_MOVE` goes on with Newton steps on its own poses
    (their Jacobian and residuals anew, the curvature kept) until a step is below `NEWTON_DONE`,
    and is finished by Levenberg–Marquardt if `NEWTON_STEPS` do not get there
    (docs/calibration.md, "Leave-one-pose-out")."""

    model: Model  # at the solution (x = 0 there)
    weights: object  # `weighting.Whitening` of each pose, or None
    hessians: np.ndarray  # (N, p, p) H_i of the whitened rows
    scores: np.ndarray  # (N, p) J_iᵀ r_i
    curvature: np.ndarray  # (N, p, p) Σ_k r_ik ∇²v_ik, symmetrised

    @classmethod
    def at(cls, fit: "Fit", data: PointData, camera: Camera, weights=None) -> "Linearised":
        """``fit`` (on ``data``) with each pose whitened by ``weights`` (None: unweighted); the
        curvature by forward differences of the Jacobian (`CURVATURE_STEP`)."""
        model = Model(data, camera, fit.sensor, fit.mount, fit.estimate_mount, fit.depth, fit.arm)
        zero = np.zeros(model.size)
        jacobian = _whiten(weights, model.jacobian(zero))
        residuals = _whiten(weights, model.residuals(zero))
        moved = [_whiten(weights, model.jacobian(step)) - jacobian for step in CURVATURE_STEP * np.eye(model.size)]
        curvature = np.stack([np.einsum("ndp,nd->np", m, residuals) for m in moved], axis=-1) / CURVATURE_STEP
        transposed = np.swapaxes(jacobian, 1, 2)
        curvature = (curvature + np.swapaxes(curvature, 1, 2)) / 2
        return cls(
            model, weights, transposed @ jacobian - curvature, (transposed @ residuals[..., None])[..., 0], curvature
        )

    def step(self, counts) -> np.ndarray:
        """The local parameters (p,) of the fit with pose i counted ``counts[i]`` times."""
        counts = np.asarray(counts, float)
        return np.linalg.solve(np.tensordot(counts, self.hessians, axes=1), counts @ self.scores)

    def refit(self, subset: PointData) -> tuple:
        """(sensor, mount, arm correction or None) of the fit redone on ``subset``'s poses (a
        `validation.Estimator`): the Newton step, continued where it moves by more than `NEWTON_MOVE`."""
        model, kept = self.model, np.searchsorted(self.model.data.poses, subset.poses)
        x = self.step(np.bincount(kept, minlength=len(model.data)))
        if np.abs(x[: model.poses_size]).max() > NEWTON_MOVE:
            return self._continued(subset, kept, x)
        return (*model.transforms(x), model.correction(x))

    def _continued(self, subset: PointData, kept, x) -> tuple:
        model = self.model
        weights = None if self.weights is None else self.weights.subset(kept)
        own = Model(
            subset, model.camera, model.sensor_ref, model.mount_ref, model.estimate_mount, model.depth, model.arm
        )
        curvature = self.curvature[kept].sum(axis=0)
        for _ in range(NEWTON_STEPS):
            jacobian = _whiten(weights, own.jacobian(x)).reshape(-1, own.size)
            residuals = _whiten(weights, own.residuals(x)).ravel()
            step = np.linalg.solve(jacobian.T @ jacobian - curvature, jacobian.T @ residuals)
            x = x + step
            if np.abs(step).max() <= NEWTON_DONE:
                return (*own.transforms(x), own.correction(x))
        sensor, mount = own.transforms(x)
        again = refine(
            subset,
            own.camera,
            sensor,
            mount,
            own.estimate_mount,
            weights=weights,
            jacobian=False,
            depth=own.depth,
            arm=own.correction(x),
        )
        return again.sensor, again.mount, again.arm


def _whiten(weights, per_pose) -> np.ndarray:
    """Apply each pose's whitening to its rows of ``per_pose`` (N, D) or (N, D, p)."""
    if weights is None:
        return per_pose
    return weights.whiten(per_pose)


def refine(
    data: PointData,
    camera: Camera,
    sensor: Transform,
    mount: Transform,
    estimate_mount: bool = False,
    loss: str = "linear",
    scale_px: float = 1.0,
    weights=None,
    jacobian: bool = True,
    depth: bool = False,
    arm=None,
) -> Fit:
    """Least-squares (``loss='linear'``: Levenberg–Marquardt) fit starting from the given poses.

    ``weights`` (`spotcal.calibrate.weighting.Whitening`) whiten each pose's residuals; without
    them depths (m) would weigh nothing against pixels, so ``depth`` goes with weights. A second,
    re-centred solve makes the reported Jacobian that of the local parameters at the solution
    itself, so its components are rotations/shifts about the estimate. ``arm``
    (`arm.ArmCorrection`): the arm error model fitted jointly, started at its values.
    """
    model = Model(data, camera, sensor, mount, estimate_mount, depth, arm)
    for _ in range(2 if jacobian else 1):
        solution = least_squares(
            lambda x, model=model: _whiten(weights, model.residuals(x)).ravel(),
            np.zeros(model.size),
            jac=lambda x, model=model: -_whiten(weights, model.jacobian(x)).reshape(-1, model.size),
            method="lm" if loss == "linear" else "trf",
            loss=loss,
            f_scale=scale_px,
            x_scale=1e-3,
        )
        found_sensor, found_mount = model.transforms(solution.x)
        model = Model(data, camera, found_sensor, found_mount, estimate_mount, depth, model.correction(solution.x))
    zero = np.zeros(model.size)
    residuals = model.residuals(zero)
    weighted_jacobian = _whiten(weights, model.jacobian(zero)) if jacobian else None
    return Fit(
        found_sensor,
        found_mount,
        residuals,
        model.mask,
        _whiten(weights, residuals),
        weighted_jacobian,
        estimate_mount,
        depth,
        weights,
        model.arm,
    )
