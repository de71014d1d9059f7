"""Maximum likelihood with both noise sources: point detection and the robot's pose reading.

The points of a pose are measured with detection noise (per frame, ``pixel_px`` per
coordinate, averaged over the pose's frames) plus a per-pose floor that frames do not average
away (``floor_px``: detection bias, settling); a 3-D camera's depths, where the fit uses them, with
their own level (``depth_m`` per point). The robot reading is wrong by a small transform in the
effector frame, ``reported = true @ error`` with ``error`` a rotation about the effector origin
(``robot_rotation_rad`` per axis) and a shift (``robot_translation_m`` per axis): the
repeatability an arm is specified by at its flange, and the error the simulator's arm makes
(`spotcal.sim.arm.perturb`); in both setups, since the camera on the effector sees the same error
from the other side (`spotcal.calibrate.points`). A rotation about the base origin instead would
move a target a metre from the base by the rotation times a metre, a lever the arm's own error
does not have. Linearised, a pose's observed residuals (its 2·M_i pixel coordinates, then its
depths) have covariance

    Σ_i = D_i + J_i diag(σ_r², σ_r², σ_r², σ_t², σ_t², σ_t²) J_iᵀ,
    D_i = diag(pixel_px² / n_i + floor_px² for pixel rows, depth_m² for depth rows),

J_i the observations' derivative with respect to the reading error. Whitening each pose with
Σ_i⁻¹ᐟ² gives the weighted least squares that is the ML fit (`Whitening` does it in O(D) per
pose, Σ_i being diagonal plus rank 6, so a 400-corner board costs no 800×800 factorisations); the
unknown levels (floor, robot, depth) are estimated by maximising the profile likelihood,
``pixel_px`` comes from the frames' scatter. Unobserved rows are left out: zero residual and
Jacobian, unit variance, so they add nothing to the fit or the likelihood.
The floor and the robot's rotation can both account for a pose's scatter, so the likelihood has a
local optimum with the rotation level at its lower bound and the floor twice the detector's bias;
started from the floor's side alone, Nelder–Mead stopped there in 2 of 50 rendered lab sessions
and 1 of 50 more with exact pixels (docs/calibration.md, "Estimator against its bound"). It is
started from both explanations and keeps the likelier.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import approx_fprime, minimize

from ..core.camera import Camera
from ..core.parallel import fork_map
from ..core.transforms import Transform, rotvec_to_matrix
from .points import PointData
from .refine import DEPTH, JACOBIAN_STEP, PIXEL, Fit, Model, camera_points, points_in_parent, refine, rows

LEVEL_BOUNDS = {"floor_px": (1e-4, 20.0), "robot_translation_m": (1e-7, 0.02), "robot_rotation_rad": (1e-7, 0.02)}
DEPTH_BOUNDS = (1e-6, 0.05)  # m: a 3-D camera's per-point depth noise, from far better than to far worse than any
SMALL_FLOOR_PX = 1e-3  # below the per-pose bias of any detector measured here (the twin's: 0.006 px)
SMALL_DEPTH_M = 1e-5
DENSE_ROWS = 96  # residual rows per pose up to which W is formed densely (`Whitening`)


@dataclass(frozen=True)
class NoiseModel:
    pixel_px: float  # per frame, per coordinate, 1σ
    floor_px: float = 0.0  # per pose, per coordinate, 1σ
    robot_translation_m: float = 0.0  # per axis, 1σ
    robot_rotation_rad: float = 0.0  # per axis, 1σ, about the effector origin

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class DepthNoiseModel(NoiseModel):
    """The levels of a fit that uses a 3-D camera's depths too."""

    depth_m: float = 0.0  # per point, 1σ of the measured depth (camera-frame z)


def reading_error(y6) -> np.ndarray:
    """The effector-frame error transform of a robot reading: rotation vector y6[:3], shift y6[3:] (m)."""
    error = np.eye(4)
    error[:3, :3] = rotvec_to_matrix(y6[:3])
    error[:3, 3] = y6[3:]
    return error


def robot_jacobians(data: PointData, camera: Camera, sensor: Transform, mount: Transform, depth=False) -> np.ndarray:
    """(N, D, 6): each pose's observations (`refine.rows`) against the error of its own reading
    (`reading_error`, at the reported effector pose), zero where unobserved. The error sits between
    the effector and the target (eye-to-hand: chain · error · mount) or between the effector and
    the camera (eye-in-hand: error · chain · mount, since the true base_in_effector is error ·
    reported⁻¹). The same error applied to every pose at once moves each pose's observations by
    its own derivative only, so one finite-difference pass gives them all."""
    model = Model(data, camera, sensor, mount, False, depth)
    if data.setup == "eye_to_hand":
        in_effector = points_in_parent(np.eye(4)[None], mount.matrix, data.target_points_m)[0]
        chain = data.chain
    else:
        in_effector = points_in_parent(data.chain, mount.matrix, data.target_points_m)
        chain = None

    def values(y):
        error = reading_error(y)
        moved = in_effector @ error[:3, :3].T + error[:3, 3]
        if chain is not None:
            moved = np.einsum("nij,kj->nki", chain[:, :3, :3], moved) + chain[:, None, :3, 3]
        return model.observables(camera_points(sensor.matrix, moved)).ravel()

    return approx_fprime(np.zeros(6), values, JACOBIAN_STEP).reshape(len(data), -1, 6)


@dataclass(frozen=True)
class Whitening:
    """W_i with W_i Σ_i W_iᵀ = I for Σ_i = diag(d_i) + J_i diag(l²) J_iᵀ (J_i (D, 6) the robot's part).

    Up to `DENSE_ROWS` rows per pose W_i is the inverse Cholesky factor of Σ_i (the four-dot
    plate's 8 rows: the calibration's numbers since the thesis pipeline). Beyond, Σ_i being
    diagonal plus rank 6 gives W_i in O(D): with A = diag(d)^-1/2 J diag(l) = U diag(s) Vᵀ
    (thin SVD), Σ = d^1/2 (I + U s² Uᵀ) d^1/2, so W = (I − U diag(1 − 1/√(1 + s²)) Uᵀ) diag(d)^-1/2
    and log det Σ = Σ log d + Σ log(1 + s²); a 17 × 24 chessboard's 816 rows then cost no
    816 × 816 factorisation at every likelihood evaluation.
    """

    logdet: np.ndarray  # (N,) log det Σ_i
    matrix: np.ndarray | None = None  # (N, D, D) dense W_i
    scale: np.ndarray | None = None  # (N, D) d^-1/2
    basis: np.ndarray | None = None  # (N, D, k) U
    shrink: np.ndarray | None = None  # (N, k) 1 − 1/√(1 + s²)

    @classmethod
    def of(cls, diagonal, robot, levels) -> "Whitening":
        """From each pose's diagonal (N, D), robot Jacobian (N, D, 6) and the six reading-error levels."""
        diagonal, robot = np.asarray(diagonal, float), np.asarray(robot, float)
        if diagonal.shape[1] <= DENSE_ROWS:
            covariances = diagonal[:, :, None] * np.eye(diagonal.shape[1])
            covariances = covariances + robot @ np.diag(np.square(levels)) @ np.swapaxes(robot, 1, 2)
            return cls(np.linalg.slogdet(covariances)[1], matrix=np.linalg.inv(np.linalg.cholesky(covariances)))
        scale = 1 / np.sqrt(diagonal)
        basis, s, _ = np.linalg.svd(robot * np.asarray(levels) * scale[..., None], full_matrices=False)
        grown = 1 + s**2
        logdet = np.log(diagonal).sum(axis=1) + np.log(grown).sum(axis=1)
        return cls(logdet, scale=scale, basis=basis, shrink=1 - 1 / np.sqrt(grown))

    def whiten(self, per_pose) -> np.ndarray:
        """W_i applied to each pose's rows of ``per_pose`` (N, D) or (N, D, p)."""
        x = np.asarray(per_pose, float)
        columns = x if x.ndim == 3 else x[..., None]  # batched matrix products, not einsum: BLAS does them
        if self.matrix is not None:
            out = self.matrix @ columns
        else:
            y = self.scale[..., None] * columns
            out = y - self.basis @ ((np.swapaxes(self.basis, 1, 2) @ y) * self.shrink[..., None])
        return out if x.ndim == 3 else out[..., 0]

    def subset(self, index) -> "Whitening":
        index = np.asarray(index)
        return Whitening(*(None if v is None else v[index] for v in vars(self).values()))


def pose_whitening(robot, frames, noise: NoiseModel, mask, kinds) -> Whitening:
    """`Whitening` of each pose's observed rows (``mask`` (N, D), ``kinds`` (D,)) under ``noise``;
    ``robot`` (N, D, 6) from `robot_jacobians` (zero where unobserved), ``frames`` (N,) averaged per pose."""
    pixel = noise.pixel_px**2 / np.broadcast_to(np.asarray(frames, float), robot.shape[:1]) + noise.floor_px**2
    depth_m = noise.depth_m if isinstance(noise, DepthNoiseModel) else 0.0
    diagonal = np.where(kinds == PIXEL, pixel[:, None], depth_m**2)
    levels = [noise.robot_rotation_rad] * 3 + [noise.robot_translation_m] * 3
    return Whitening.of(np.where(mask, diagonal, 1.0), robot, levels)


def _names(depth: bool) -> list[str]:
    return [*LEVEL_BOUNDS, *(["depth_m"] if depth else [])]


def _bounds(depth: bool) -> list[tuple[float, float]]:
    return [*LEVEL_BOUNDS.values(), *([DEPTH_BOUNDS] if depth else [])]


def _levels(noise: NoiseModel, depth: bool) -> np.ndarray:
    return np.log([np.clip(getattr(noise, k), lo, hi) for k, (lo, hi) in zip(_names(depth), _bounds(depth))])


def _starting_levels(robot, observed: Model, pixel_px: float, rms_px: float) -> list[NoiseModel]:
    """Two explanations of the unweighted fit's pixel scatter ``rms_px``: all of it a per-pose
    floor, or all of it the robot's, half from the rotation and half from the shift (levels that
    give that pixel variance on average over the poses' observed pixel rows); the depth level,
    where there is one, the depths' scatter about the same fit in both."""
    rms_px = max(rms_px, SMALL_FLOOR_PX)
    pixels = observed.mask & (observed.kinds == PIXEL)
    per_level = (np.mean(np.sum(robot[..., k] ** 2, axis=-1)[pixels]) for k in (slice(0, 3), slice(3, 6)))
    rotation, translation = (rms_px / np.sqrt(2 * g) for g in per_level)
    explanations = [
        NoiseModel(pixel_px, rms_px, 1e-4, 1e-4),
        NoiseModel(pixel_px, SMALL_FLOOR_PX, translation, rotation),
    ]
    if not observed.depth:
        return explanations
    depths = observed.mask & (observed.kinds == DEPTH)
    depth_m = max(float(np.sqrt(np.mean(observed.residuals(np.zeros(observed.size))[depths] ** 2))), SMALL_DEPTH_M)
    return [DepthNoiseModel(**asdict(n), depth_m=depth_m) for n in explanations]


def fit_with_noise(
    data: PointData,
    camera: Camera,
    sensor: Transform,
    mount: Transform,
    estimate_mount: bool,
    noise: NoiseModel,
    depth: bool = False,
    jacobian: bool = True,
    arm=None,
) -> Fit:
    """The weighted (ML) fit for known noise levels, linearised at the given start (and with the
    arm error model ``arm``, `arm.ArmCorrection`, fitted jointly from its values)."""
    weights = noise_whitening(data, camera, sensor, mount, noise, depth, arm)
    return refine(data, camera, sensor, mount, estimate_mount, weights=weights, jacobian=jacobian, depth=depth, arm=arm)


def noise_whitening(data: PointData, camera: Camera, sensor: Transform, mount: Transform, noise, depth=False, arm=None):
    """`pose_whitening` of ``data``'s poses under ``noise``, its reading error linearised at (sensor,
    mount) and the readings as the arm model ``arm`` corrects them."""
    robot = robot_jacobians(data if arm is None else arm.apply(data), camera, sensor, mount, depth)
    mask, kinds = rows(data, depth)
    return pose_whitening(robot, data.frames, noise, mask, kinds)


def profile_deviance(data: PointData, camera: Camera, start: Fit, pixel_px: float, depth: bool = False):
    """−2 log-likelihood (up to a constant) of the noise levels as a function of their logarithms
    (`LEVEL_BOUNDS` order, then the depth level with ``depth``), the calibration profiled out, and
    the `NoiseModel` of such levels, and the robot Jacobians (`robot_jacobians`) at ``start``.

    The weighted fit at each trial level is one Gauss–Newton step from ``start``, the plain fit,
    with the residuals then computed exactly: the two fits differ by ~1e-4 rad and m, where the
    model is linear to far below the detection noise (tests/calibrate/test_calibrate.py compares
    it with the iterated fit), and one step with one projection replaces Levenberg–Marquardt's
    iterations at each level tried.
    """
    robot = robot_jacobians(
        data if start.arm is None else start.arm.apply(data), camera, start.sensor, start.mount, depth
    )
    model = Model(data, camera, start.sensor, start.mount, start.estimate_mount, depth, start.arm)
    zero = np.zeros(model.size)
    pixels, residuals = model.jacobian(zero), model.residuals(zero)
    names = _names(depth)

    def noise(log_levels) -> NoiseModel:
        return (DepthNoiseModel if depth else NoiseModel)(pixel_px, **dict(zip(names, np.exp(log_levels))))

    def deviance(log_levels) -> float:
        weights = pose_whitening(robot, data.frames, noise(log_levels), model.mask, model.kinds)
        weighted = weights.whiten(residuals).ravel()
        design = weights.whiten(pixels).reshape(weighted.size, -1)
        step = np.linalg.lstsq(design, weighted, rcond=None)[0]
        stepped = weights.whiten(model.residuals(step))
        return float(np.sum(stepped**2) + np.sum(weights.logdet))

    return deviance, noise, robot


def estimate_noise(
    data: PointData, camera: Camera, start: Fit, pixel_px: float, depth: bool = False
) -> tuple[Fit, NoiseModel]:
    """ML fit with the floor, robot (and depth) levels chosen by the profile likelihood (``pixel_px``
    given), with ``start``'s arm error model (`arm`) where it has one."""
    negative_log_likelihood, model, robot = profile_deviance(data, camera, start, pixel_px, depth)
    observed = Model(data, camera, start.sensor, start.mount, False, depth, start.arm)

    def search(initial: NoiseModel):
        return minimize(
            negative_log_likelihood,
            _levels(initial, depth),
            method="Nelder-Mead",
            bounds=[tuple(np.log(b)) for b in _bounds(depth)],
            options={"xatol": 0.05, "fatol": 0.01, "maxfev": 400},
        )

    runs = fork_map(search, _starting_levels(robot, observed, pixel_px, start.rms_px))  # independent searches
    noise = model(min(runs, key=lambda run: run.fun).x)
    fit = fit_with_noise(data, camera, start.sensor, start.mount, start.estimate_mount, noise, depth, arm=start.arm)
    return fit, noise
