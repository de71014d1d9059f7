"""One-point targets (one marker, a sphere, the centre of one ArUco tag) seen by a 3-D camera: the
sensor pose and the point's position on the mount, not the mount's orientation (a point has none).

With chain_i as in `points` (effector_in_base eye-to-hand, its inverse eye-in-hand) and q the point
in the mount's parent frame (the effector's eye-to-hand, the base's eye-in-hand), a pose's measured
point p_i (camera frame, m) is

    p_i = sensor⁻¹ · chain_i · q,    i.e.    R_s p_i + t_s = A_i q + b_i    (chain_i = [A_i | b_i]),

linear in (R_s taken as a free 3x3, t_s, q): 15 unknowns, 3 equations a pose, so the start needs
`MIN_POSES` poses. R_s is then made the nearest rotation (SVD), (t_s, q) solved again with it, and
all refined by least squares of the camera-frame distances (m), the ``points_3d_ls`` fit of other
targets. The 1σ is that fit's cluster-robust sandwich (`uncertainty.sandwich`); each pose is
predicted from the others as for every target (`validation.leave_one_out`).

With pixels only a pose gives 2 equations for the same 9 unknowns (6 with the mount known):
`poses_for_pixels` counts ⌈9 / 2⌉ = 5 poses (3 with the mount known) as the fewest such a session
would need, and spotcal has no solver for it, so it is refused (`require_3d`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from ..core.camera import Camera
from ..core.errors import SessionError
from ..core.transforms import Transform
from .outputs import frames_sentence, method_entry
from .points import Estimate, PointData
from .refine import camera_points, perturbed
from .uncertainty import sandwich, sigma_components
from .validation import UNWEIGHTED, headline, leave_one_out, reprojection_rms_px, summary

METHOD = "points_3d_ls"
MIN_POSES = 5  # the linear start: 15 unknowns, 3 equations a pose
SENSOR_UNKNOWNS, POINT_UNKNOWNS = 6, 3


def poses_for_pixels(mount_known: bool) -> int:
    """The fewest poses a one-point target seen in pixels only would need: 2 equations a pose for
    the sensor's 6 unknowns and, unless the mount is known, the point's 3."""
    return math.ceil((SENSOR_UNKNOWNS + (0 if mount_known else POINT_UNKNOWNS)) / 2)


def require_3d(data: PointData, mount_known: bool, path) -> None:
    """Refuse a one-point target without camera-frame 3-D observations, saying what it would need."""
    if data.located.any():
        return
    raise SessionError(
        path,
        "a target of one point seen in pixels only: each pose gives 2 equations for the "
        f"{SENSOR_UNKNOWNS + (0 if mount_known else POINT_UNKNOWNS)} unknowns (the camera's pose"
        f"{'' if mount_known else ' and the point on its mount'}), so it would need at least "
        f"{poses_for_pixels(mount_known)} poses and a pixel-only solver spotcal does not have; give the point's "
        "camera-frame position (x, y, z in observations.csv, from a 3-D camera), or use a target of 4 or more points",
    )


def linear_start(chain, measured_m) -> tuple[np.ndarray, np.ndarray]:
    """(sensor 4x4, q (3,)) from the poses' chains (N, 4, 4) and measured points (N, 3) (module docstring)."""
    design = np.vstack([np.hstack([np.kron(np.eye(3), p), np.eye(3), -c[:3, :3]]) for c, p in zip(chain, measured_m)])
    if np.linalg.matrix_rank(design) < design.shape[1]:
        raise ValueError("the poses do not fix the linear start's unknowns")
    x = np.linalg.lstsq(design, np.concatenate([c[:3, 3] for c in chain]), rcond=None)[0]
    u, _, vt = np.linalg.svd(x[:9].reshape(3, 3))
    rotation = u @ np.diag([1, 1, np.linalg.det(u @ vt)]) @ vt
    rows = np.vstack([np.hstack([np.eye(3), -c[:3, :3]]) for c in chain])
    rhs = np.concatenate([c[:3, 3] - rotation @ p for c, p in zip(chain, measured_m)])
    rest = np.linalg.lstsq(rows, rhs, rcond=None)[0]
    sensor = np.eye(4)
    sensor[:3, :3], sensor[:3, 3] = rotation, rest[:3]
    return sensor, rest[3:]


def fit(chain, measured_m, sensor, point_m, estimate_mount: bool = True) -> tuple:
    """(sensor 4x4, q (3,), Jacobian (N, 3, p), residuals (N, 3) m): the least squares of the
    camera-frame distances from (``sensor``, ``point_m``); q kept where not ``estimate_mount``."""
    homogeneous = np.asarray(chain, float)

    def parts(x):
        q = point_m + (x[6:9] if estimate_mount else 0.0)
        return perturbed(sensor, x[:6]), q

    def residuals(x):
        moved, q = parts(x)
        in_parent = (homogeneous[:, :3, :3] @ q + homogeneous[:, :3, 3])[:, None]
        return (camera_points(moved, in_parent)[:, 0] - measured_m).ravel()

    size = SENSOR_UNKNOWNS + (POINT_UNKNOWNS if estimate_mount else 0)
    solved = least_squares(residuals, np.zeros(size), method="lm", x_scale=1e-3)
    found, q = parts(solved.x)
    return found, q, solved.jac.reshape(len(chain), 3, size), solved.fun.reshape(-1, 3)


def _transforms(data: PointData, mount: Transform, sensor, q) -> tuple[Transform, Transform]:
    """The sensor, and the mount that puts the target's point at q (its orientation: the stated one's, or none)."""
    matrix = mount.matrix.copy()
    matrix[:3, 3] = q - matrix[:3, :3] @ data.target_points_m[0]
    return (
        Transform.from_matrix(sensor, *data.sensor_frames),
        Transform.from_matrix(matrix, *data.mount_frames),
    )


def calibrate_one_point(
    session: str, data: PointData, camera: Camera, mount: Transform, mount_known: bool, dropped=(), path="points.csv"
) -> dict:
    """calibration.json of a one-point target with 3-D observations (module docstring): the sensor,
    the point's place on the mount, the 1σ of both and every pose predicted from the others."""
    require_3d(data, mount_known, path)
    located = data.located[:, 0]
    rejected = [{"pose": int(p), "reason": "no 3-D measurement of the point"} for p in data.poses[~located]]
    used = data.subset(np.flatnonzero(located))
    if len(used) < MIN_POSES:
        raise SessionError(
            path,
            f"{len(used)} poses with a 3-D measurement of the point; a one-point target needs at least {MIN_POSES} "
            "(the linear start's 15 unknowns, 3 equations a pose)",
        )
    measured = used.points_in_camera_m[:, 0]
    try:
        start_sensor, start_q = linear_start(used.chain, measured)
    except ValueError:
        raise SessionError(
            path,
            "the arm's poses do not fix the camera and the point: the effector must turn about two different "
            "axes between poses (pure translations leave the point's place on the mount open)",
        ) from None
    if mount_known:
        start_q = (mount.matrix @ np.r_[data.target_points_m[0], 1.0])[:3]
    sensor, q, jac, residuals = fit(used.chain, measured, start_sensor, start_q, not mount_known)
    sensor_t, mount_t = _transforms(used, mount, sensor, q)

    def estimator(subset: PointData):
        again = fit(subset.chain, subset.points_in_camera_m[:, 0], sensor, q, not mount_known)
        return _transforms(subset, mount, again[0], again[1])

    table = leave_one_out(used, camera, estimator)
    cov = sandwich(jac, residuals)
    estimate = Estimate(METHOD, sensor_t, mount_t, used.poses.tolist())
    return document(session, used, estimate, cov, table, not mount_known, [*dropped, *rejected], camera)


def document(session, used: PointData, estimate: Estimate, cov, table, estimate_mount: bool, rejected, camera) -> dict:
    """calibration.json of a one-point calibration, with the keys of every other target's."""
    sensor, mount = estimate.sensor, estimate.mount
    uncertainty = {
        **sigma_components(cov),
        "model": "cluster-robust Jacobian sandwich (per pose, CR3) of the unweighted 3-D least squares; rotation "
        f"about {sensor.parent} axes",
        "bootstrap": {},
    }
    if estimate_mount:
        uncertainty[mount.name] = {"translation_mm": np.sqrt(np.diag(cov)[6:9]) * 1e3}
    rms_px = reprojection_rms_px(estimate, used, camera)
    return {
        "session": session,
        "setup": used.setup,
        sensor.name: sensor.matrix,
        mount.name: mount.matrix,
        "target_mount_estimated": estimate_mount,
        "target_mount_orientation_estimated": False,
        "method": METHOD,
        "method_choice": {
            "rule": "a one-point target with 3-D observations: the 3-D least squares, the one method that applies "
            '(docs/calibration.md, "One-point targets")'
        },
        "methods": {
            METHOD: method_entry(
                estimate, rms_px, **{sensor.name: sensor.matrix, mount.name: mount.matrix}, validation=headline(table)
            )
        },
        "uncertainty": uncertainty,
        "validation": summary(table, UNWEIGHTED),
        "poses_rejected": sorted(rejected, key=lambda r: r["pose"]),
        "warnings": [],
        "frames": frames_sentence(sensor, mount)
        + f"; {mount.name}'s position puts the target's one point where it is, its rotation is not estimated "
        "(one point has no orientation: the stated one, or none)",
    }
