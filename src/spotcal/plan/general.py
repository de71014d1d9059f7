"""Planning for any target and either setup, on the calibration's own model (issue 27).

A candidate's predicted information is the engine's (`spotcal.calibrate.uncertainty.data_information`):
the derivative of the target points it shows with respect to the sensor (and the mount, where the
calibration estimated it), weighted by the calibration's noise model, in the setup's chain
(`spotcal.calibrate.points.chain_of`). Nothing in it knows which target it is.

Candidates are new arm poses between those recorded: two recorded poses mixed (joint angles when
the session has a URDF and joints, else positions and rotations), moved by up to the hull margin
and turned by up to `TURN_DEG`. One is kept when (`view_problems` says why not):

* reachable: within the URDF's joint limits; with Cartesian readings only, within the convex hull
  of the recorded effector positions plus ``hull_margin_m``;
* the target in view, under the calibration's estimate: a chessboard, a circle grid or a set of
  points wholly inside the image with `MARGIN_PX`, a ChArUco board with at least the corners its
  detector needs (`spotcal.detect.boards.MIN_POINTS`);
* within the depth of field the session's accepted views show: the target centre's depth within
  the range seen, widened by ``depth_margin`` (a fraction) each way;
* tilted no more than the session's accepted views were (the angle between the target's normal
  and the line of sight);
* no collision with the table: the target's points and the camera stay above the lowest point
  the recorded poses put either at (base z; the table is taken to be below all of them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError
from scipy.spatial.transform import Rotation, Slerp

from ..calibrate.arm import ArmCorrection
from ..calibrate.points import MOUNT_PARENT, SENSOR_PARENT, PointData, chain_of
from ..calibrate.uncertainty import data_information
from ..calibrate.weighting import NoiseModel
from ..core.camera import Camera, project_px
from ..core.transforms import Transform
from ..detect.boards import MIN_POINTS
from .information import prior_information
from .planner import Target, exchange, greedy

MARGIN_PX = 10.0  # the target's points this far inside the image
DEPTH_MARGIN = 0.10  # the depth range seen, widened by this fraction each way
HULL_MARGIN_M = 0.05  # Cartesian readings only: candidates this far outside the recorded positions' hull at most
TURN_DEG = 10.0  # a candidate's rotation away from the mix of its two recorded poses, at most
JOINT_JITTER_RAD = 0.05  # with joint angles: each joint moved by up to this from the mix
PARTIAL_TARGETS = ("charuco",)  # targets a view may show in part


@dataclass(frozen=True)
class Scene:
    """What the general planner knows: the setup, camera, the calibration's sensor and mount (4x4),
    the target's points and the limits the session's own views set."""

    setup: str
    camera: Camera
    sensor: np.ndarray
    mount: np.ndarray
    points_m: np.ndarray  # (M, 3) target frame
    needed: int  # target points that must be in view
    depth_m: tuple[float, float]
    max_tilt_deg: float
    table_z_m: float
    hull: np.ndarray | None = None  # (F, 4) facet planes of the recorded positions' hull (Cartesian readings)
    hull_margin_m: float = HULL_MARGIN_M
    margin_px: float = MARGIN_PX


def target_in_camera(scene: Scene, effector_in_base) -> np.ndarray:
    """(N, 4, 4) the target's pose in the camera at each arm pose: sensor⁻¹ · chain · mount."""
    chain = chain_of(np.asarray(effector_in_base, float).reshape(-1, 4, 4), scene.setup)
    return np.linalg.inv(scene.sensor) @ chain @ scene.mount


def _apply(matrices: np.ndarray, points: np.ndarray) -> np.ndarray:
    return points @ matrices[:, :3, :3].transpose(0, 2, 1) + matrices[:, None, :3, 3]


def depth_and_tilt(views: np.ndarray, points_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Depth of the target's centre (m) and its tilt (deg: its normal against the line of sight) in
    each view (N, 4, 4, target_in_camera)."""
    centre = _apply(views, points_m.mean(axis=0, keepdims=True))[:, 0]
    cosine = np.abs(np.sum(views[:, :3, 2] * centre, axis=1)) / np.linalg.norm(centre, axis=1)
    return centre[:, 2], np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))


def _lowest_z(scene_setup: str, sensor, mount, points_m, effector_in_base) -> np.ndarray:
    """(N,) the lowest base z of the target's points and the camera at each arm pose."""
    e = np.asarray(effector_in_base, float).reshape(-1, 4, 4)
    if scene_setup == "eye_to_hand":
        target_z = _apply(e @ mount, points_m)[..., 2].min(axis=1)
        camera_z = np.full(len(e), sensor[2, 3])
    else:
        target_z = np.full(len(e), _apply(mount[None], points_m)[0, :, 2].min())
        camera_z = (e @ sensor)[:, 2, 3]
    return np.minimum(target_z, camera_z)


def in_view(scene: Scene, effector_in_base) -> np.ndarray:
    """(N, M) which target points each arm pose shows inside the image (with the margin), in front."""
    in_camera = _apply(target_in_camera(scene, effector_in_base), scene.points_m)
    with np.errstate(divide="ignore", invalid="ignore"):
        px = project_px(scene.camera, in_camera)
    m, cam = scene.margin_px, scene.camera
    return (
        (in_camera[..., 2] > 0)
        & (px[..., 0] >= m)
        & (px[..., 1] >= m)
        & (px[..., 0] <= cam.width - 1 - m)
        & (px[..., 1] <= cam.height - 1 - m)
    )


def view_problems(scene: Scene, effector_in_base) -> list[str | None]:
    """Why each arm pose (N, 4, 4) would not be a usable new pose (module docstring), or None."""
    e = np.asarray(effector_in_base, float).reshape(-1, 4, 4)
    seen = in_view(scene, e).sum(axis=1)
    depth, tilt = depth_and_tilt(target_in_camera(scene, e), scene.points_m)
    lowest = _lowest_z(scene.setup, scene.sensor, scene.mount, scene.points_m, e)
    outside = (
        (e[:, :3, 3] @ scene.hull[:, :3].T + scene.hull[:, 3]).max(axis=1)
        if scene.hull is not None
        else np.full(len(e), -np.inf)
    )
    lo, hi = scene.depth_m
    problems: list[str | None] = []
    for k in range(len(e)):
        if outside[k] > scene.hull_margin_m:
            problems.append(f"more than {scene.hull_margin_m:g} m outside the recorded poses' hull")
        elif seen[k] < scene.needed:
            problems.append(f"{seen[k]} of the target's points in view, {scene.needed} needed")
        elif not lo <= depth[k] <= hi:
            problems.append(f"target {depth[k]:.2f} m from the camera, outside the {lo:.2f}..{hi:.2f} m seen")
        elif tilt[k] > scene.max_tilt_deg:
            problems.append(f"target tilted {tilt[k]:.0f} degrees, more than the {scene.max_tilt_deg:.0f} seen")
        elif lowest[k] < scene.table_z_m:
            problems.append("below the lowest point of the recorded poses (the table)")
        else:
            problems.append(None)
    return problems


def hull_planes(positions_m) -> np.ndarray | None:
    """Facet planes (F, 4: unit normal, offset; inside ≤ 0) of the positions' convex hull, None when
    they span no volume (then only the margin about them is not checked)."""
    try:
        return ConvexHull(np.asarray(positions_m, float)).equations
    except (QhullError, ValueError):
        return None


def needed_points(target_type: str, count: int) -> int:
    """Points a view must show: all of them, or for a ChArUco board what its detector needs."""
    return min(MIN_POINTS, count) if target_type in PARTIAL_TARGETS else count


def scene_of(
    setup: str,
    camera: Camera,
    sensor: np.ndarray,
    mount: np.ndarray,
    points_m,
    target_type: str,
    accepted_effector_in_base,
    cartesian: bool,
    depth_margin: float = DEPTH_MARGIN,
    hull_margin_m: float = HULL_MARGIN_M,
) -> Scene:
    """The `Scene` the session's accepted poses (N, 4, 4) set: their depth range (widened by
    ``depth_margin``), their largest tilt, the lowest point (the table) and, for ``cartesian``
    readings, their positions' hull."""
    points_m = np.asarray(points_m, float)
    accepted = np.asarray(accepted_effector_in_base, float).reshape(-1, 4, 4)
    probe = Scene(setup, camera, sensor, mount, points_m, 0, (0, np.inf), 180.0, -np.inf)
    depth, tilt = depth_and_tilt(target_in_camera(probe, accepted), points_m)
    return Scene(
        setup,
        camera,
        np.asarray(sensor, float),
        np.asarray(mount, float),
        points_m,
        needed_points(target_type, len(points_m)),
        (float(depth.min()) * (1 - depth_margin), float(depth.max()) * (1 + depth_margin)),
        float(tilt.max()),
        float(_lowest_z(setup, sensor, mount, points_m, accepted).min()),
        hull_planes(accepted[:, :3, 3]) if cartesian else None,
        hull_margin_m,
    )


def _ball(rng, count: int, radius: float) -> np.ndarray:
    """(count, 3) uniform in a ball of ``radius``."""
    direction = rng.normal(size=(count, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return direction * radius * rng.uniform(size=(count, 1)) ** (1 / 3)


def cartesian_mixes(recorded: np.ndarray, count: int, rng, margin_m: float = HULL_MARGIN_M) -> np.ndarray:
    """(count, 4, 4) effector poses between pairs of recorded ones (N, 4, 4): positions mixed and
    moved by up to ``margin_m``, rotations slerped and turned by up to `TURN_DEG`."""
    pairs = rng.integers(0, len(recorded), size=(count, 2))
    share = rng.uniform(size=count)
    shift, turn = _ball(rng, count, margin_m), _ball(rng, count, np.radians(TURN_DEG))
    out = np.tile(np.eye(4), (count, 1, 1))
    for k, ((i, j), t) in enumerate(zip(pairs, share)):
        ends = Rotation.from_matrix(recorded[[i, j], :3, :3])
        out[k, :3, :3] = (Rotation.from_rotvec(turn[k]) * Slerp([0, 1], ends)(t)).as_matrix()
        out[k, :3, 3] = (1 - t) * recorded[i, :3, 3] + t * recorded[j, :3, 3] + shift[k]
    return out


def joint_mixes(recorded_q: np.ndarray, lower, upper, count: int, rng) -> np.ndarray:
    """(count, J) joint angles between pairs of recorded ones, moved by up to `JOINT_JITTER_RAD`,
    clipped to the limits."""
    pairs = rng.integers(0, len(recorded_q), size=(count, 2))
    share = rng.uniform(size=(count, 1))
    q = (1 - share) * recorded_q[pairs[:, 0]] + share * recorded_q[pairs[:, 1]]
    q += rng.uniform(-JOINT_JITTER_RAD, JOINT_JITTER_RAD, size=q.shape)
    return np.clip(q, lower, upper)


@dataclass(frozen=True)
class PointCandidate:
    effector_in_base: Transform
    q_rad: np.ndarray | None  # None with Cartesian readings only
    depth_m: float
    centre_px: np.ndarray  # (u, v) of the target's centre under the estimate


def sample(scene: Scene, recorded: np.ndarray, count: int, rng, robot=None, recorded_q=None, tries: int = 8):
    """Up to ``count`` usable candidates (`PointCandidate`) from ``tries`` × ``count`` mixes: of the
    joint angles with a ``robot`` and ``recorded_q``, else of the effector poses."""
    if robot is not None and recorded_q is not None:
        q = joint_mixes(np.asarray(recorded_q, float), robot.lower_limits, robot.upper_limits, tries * count, rng)
        poses = np.stack([robot.effector_in_base(row).matrix for row in q])
    else:
        q, poses = None, cartesian_mixes(np.asarray(recorded, float), tries * count, rng, scene.hull_margin_m)
    views = target_in_camera(scene, poses)
    depth, _ = depth_and_tilt(views, scene.points_m)
    centre = _apply(views, scene.points_m.mean(axis=0, keepdims=True))
    with np.errstate(divide="ignore", invalid="ignore"):
        centre_px = project_px(scene.camera, centre)[:, 0]
    found = []
    for k, why in enumerate(view_problems(scene, poses)):
        if why is None:
            pose = Transform.from_matrix(poses[k], "effector", "base")
            found.append(PointCandidate(pose, None if q is None else q[k], float(depth[k]), centre_px[k]))
        if len(found) == count:
            break
    return found


def information(
    scene: Scene, effector_in_base, frames: int, noise: NoiseModel, estimate_mount: bool, arm=None
) -> np.ndarray:
    """(N, p, p) the information each arm pose adds, from the points it shows (the engine's model;
    with the calibration's ``arm`` error model, `arm.ArmCorrection`, its parameters too)."""
    e = np.asarray(effector_in_base, float).reshape(-1, 4, 4)
    seen = in_view(scene, e)
    pixels = np.where(seen[..., None], np.zeros(2), np.nan)
    data = PointData(np.arange(len(e)), e, pixels, np.full(len(e), frames), scene.points_m, scene.setup)
    sensor = Transform.from_matrix(scene.sensor, "camera", SENSOR_PARENT[scene.setup])
    mount = Transform.from_matrix(scene.mount, "target", MOUNT_PARENT[scene.setup])
    return data_information(data, sensor, mount, scene.camera, noise, estimate_mount, arm)


def arm_weights(arm, effector_in_base, target: Target = Target()) -> np.ndarray:
    """(arm.size,) 1 / target² of what each of the ``arm`` model's parameters moves across the arm
    poses (N, 4, 4): B's entry (i, j) shifts position i by B_ij (t_j − t̄_j), so its unit is the
    RMS of t_j − t̄_j over the poses against the translation target; C's turns likewise against the
    rotation target; the target's scale s shifts by (s − 1) |t − t̄|; a joint offset (rad) counts as
    a rotation."""
    to_target_m, to_target_rad = target.translation_mm * 1e-3, np.radians(target.rotation_deg)
    if not isinstance(arm, ArmCorrection):
        return np.full(arm.size, 1 / to_target_rad**2)
    offset = np.asarray(effector_in_base, float)[:, :3, 3] - arm.centre_m
    spread_sq = np.mean(offset**2, axis=0)  # (3,) m², per axis j
    if arm.name == "target_scale":
        return np.array([spread_sq.sum() / to_target_m**2])
    position = np.tile(spread_sq, 3) / to_target_m**2
    turn = np.tile(spread_sq, 3) / to_target_rad**2
    return position if arm.name == "affine" else np.concatenate([position, turn])


def choose_recorded(
    scene: Scene,
    effector_in_base,
    count: int,
    frames,
    noise: NoiseModel,
    estimate_mount: bool,
    criterion: str = "a",
    arm=None,
) -> list[int]:
    """Indices of ``count`` of the arm poses (N, 4, 4), in the order the planner picks them starting
    from nothing but the prior: the planner with recorded poses as its candidates
    (benchmarks/plan_real.py's retrospective check); ``arm``: as `information`, its parameters
    weighed beside the sensor's (`arm_weights`) and greedy's set improved by swaps (`planner.exchange`:
    from a bare prior no one pose determines the arm's many parameters). Without an arm model one
    board view determines the whole chain, and the swaps, measured on the real sessions, predicted
    the held-out poses no better (docs/history/planning.md)."""
    offer = information(scene, effector_in_base, frames, noise, estimate_mount, arm)
    prior = prior_information(offer.shape[-1])
    if arm is None:
        return greedy(prior, offer, count, criterion, Target())
    weights = arm_weights(arm, effector_in_base)
    return exchange(
        prior, offer, greedy(prior, offer, count, criterion, Target(), weights), criterion, Target(), weights
    )
