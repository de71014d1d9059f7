"""Whether a calibration is believable, in plain sentences (calibration.json's ``warnings``).

A least-squares fit always returns an answer; these checks say when it should not be believed,
and, where a cause can be tested cheaply, which cause it is (docs/calibration.md, "Warnings"):

* the fit itself: a noise level at the upper bound of its search (`weighting.LEVEL_BOUNDS`: the
  data are worse than any noise the model allows), a robot error larger than an arm's
  (`ARM_TRANSLATION_M`, `ARM_ROTATION_RAD`), a reprojection rms above what the measured detection
  noise and an arm's error together explain (a χ² bound), poses predicted from the others farther
  than an arm's error (the leave-one-pose-out validation);
* the readings against the images, independently of the calibration: for either setup the
  relative motions chain_i · chain_j⁻¹ (as the robot reports them) and view_i · view_j⁻¹ (as the
  camera sees them) are conjugate by the sensor pose, so one rotation maps the rotation vectors
  of the one onto the other's whatever the sensor (`hand_eye_misfit`). Readings that disagree are
  tested under the other readings a user may have meant (quaternions w-first or conjugated, the
  inverse transform, joint angles in degrees, the readings shifted by one pose); one that agrees
  is named as the cause, else the readings are said not to match the images;
* the camera, where a board's views can test it (`lens_warnings`).

Positions farther from the base than any arm reaches (`MAX_REACH_M`) are refused (`check_reach`):
no answer from them is meaningful; so is an answer whose camera is that far from the base or the
flange (`check_camera_distance`: a target's size in millimetres given as metres). A target whose
size the arm's translations measure off the stated one is named with the factor (`scale_warning`).
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation

from ..core.camera import Camera
from ..core.errors import SessionError
from ..core.lens_fit import MIN_VIEWS as MIN_INTRINSIC_VIEWS
from ..core.lens_fit import Views, estimate, fit_given
from ..core.robot import load_robot, urdf_path
from ..core.transforms import Transform
from ..session.model import POSE_COLUMNS, Session, joint_columns
from .points import PointData, chain_of
from .refine import PIXEL, Fit, rows
from .weighting import LEVEL_BOUNDS, NoiseModel, robot_jacobians

MAX_REACH_M = 5.0  # the largest industrial arms reach ~3.5 m from their base
ARM_TRANSLATION_M = 0.005  # an arm's absolute accuracy is ~1 mm; "a few mm" is already a bad reading
ARM_ROTATION_RAD = np.radians(0.5)
AT_BOUND = 0.95  # of the upper bound: the levels are searched in log space to ±5 % (`weighting.estimate_noise`)
# two readings each wrong by an arm's rotation error make their relative angle wrong by up to twice that
ANGLE_MISMATCH_RAD = 2 * ARM_ROTATION_RAD
CHI2_Z = 3.09  # one-sided 0.1 % normal quantile: the χ² bound's z (Wilson–Hilferty)
LENS_EXCESS = 2.0  # stated/refitted squared residuals: the lens's own error adds as much as the detection noise
LEVEL_WORDS = {
    "floor_px": ("per-pose pixel floor", "px", 1.0),
    "robot_translation_m": ("robot translation error", "mm", 1e3),
    "robot_rotation_rad": ("robot rotation error", "°", np.degrees(1.0)),
}


def check_reach(effector_in_base, poses_csv) -> None:
    """Refuse readings farther from the base than any arm reaches (``effector_in_base`` (N, 4, 4),
    one per row of ``poses_csv``): positions in millimetres, most likely."""
    distance_m = np.linalg.norm(np.asarray(effector_in_base, float)[:, :3, 3], axis=1)
    far = np.flatnonzero(distance_m > MAX_REACH_M)
    if far.size:
        raise SessionError(
            poses_csv,
            f"the effector is {distance_m[far[0]]:.4g} m from the base, farther than any arm reaches "
            f"({MAX_REACH_M:g} m): positions must be in metres (millimetres given?)",
            int(far[0]) + 1,
        )


# what sets each target type's size in session.yaml, and how a sentence names it
TARGET_SIZE = {
    "chessboard": ("the chessboard's squares look", "target/square"),
    "charuco": ("the ChArUco board's squares look", "target/square and target/marker"),
    "circles": ("the circle grid's spacing looks", "target/spacing"),
    "asymmetric_circles": ("the circle grid's spacing looks", "target/spacing"),
    "four_dots": ("the plate's dots look", "target/side"),
    "points": ("the target's points look", "the coordinates of target/points' file"),
}


def scale_warning(target_type: str, scale: float, sigma: float) -> str:
    """The sentence naming a target measured at ``scale`` ± ``sigma`` times its stated size (the
    arm model's ``target_scale``, fitted against the arm's translations)."""
    looks, key = TARGET_SIZE[target_type]
    percent, sigma_percent = abs(scale - 1) * 100, sigma * 100
    decimals = max(1, -int(np.floor(np.log10(sigma_percent)))) if sigma_percent > 0 else 1
    way = "larger" if scale > 1 else "smaller"
    return (
        f"{looks[0].upper()}{looks[1:]} {percent:.{decimals}f} ± {sigma_percent:.{decimals}f} % {way} than stated "
        f"(the target measures {scale:.4f} times its stated size against the arm's translations): measure the "
        f"print and correct {key} in session.yaml (or the arm's lengths are off by as much)"
    )


def check_camera_distance(sensors: dict[str, Transform], target_type: str, folder, warnings=()) -> None:
    """Refuse a calibration whose camera is farther from the base (eye-to-hand) or the flange
    (eye-in-hand) than any lab puts it (`MAX_REACH_M`) in any of ``sensors`` (method -> its sensor
    pose: the answer, and the fits of the target as stated, which an arm model's target scale may
    have pulled back). The cause named: a reading mistake `warnings` found (`MOST_LIKELY`, at the
    session ``folder``'s poses.csv), else the units of the target's size (session.yaml: millimetres
    given as metres put the camera 1000 times too far)."""
    distances_m = {name: float(np.linalg.norm(sensor.translation_m)) for name, sensor in sensors.items()}
    name = max(sorted(distances_m), key=distances_m.get)
    if distances_m[name] <= MAX_REACH_M:
        return
    sensor = sensors[name]
    frame = "robot's base" if sensor.parent == "base" else "flange (the effector)"
    seen = (
        f"the calibration puts the camera {distances_m[name]:.4g} m from the {frame} ({sensor.name} of {name}), "
        f"farther than any lab ({MAX_REACH_M:g} m); not exported: "
    )
    cause = next((w for w in warnings if w.startswith(MOST_LIKELY)), None)
    if cause is not None:
        raise SessionError(Path(folder) / "poses.csv", seen + cause[0].lower() + cause[1:])
    raise SessionError(
        Path(folder) / "session.yaml",
        f"{seen}check the units of {TARGET_SIZE[target_type][1]} (metres: millimetres given as metres put the "
        "camera 1000 times too far) and of poses.csv's positions (metres)",
    )


def level_warnings(noise: NoiseModel) -> list[str]:
    """Noise levels at the upper bound of their search, and robot errors larger than an arm's."""
    out = []
    for name, (_, upper) in LEVEL_BOUNDS.items():
        value = getattr(noise, name)
        words, unit, scale = LEVEL_WORDS[name]
        if value >= AT_BOUND * upper:
            out.append(
                f"The fitted {words} is at the largest the noise model allows ({upper * scale:g} {unit}): "
                "the data disagree with the model by more than any noise it admits."
            )
    translation, rotation = noise.robot_translation_m, noise.robot_rotation_rad
    if translation > ARM_TRANSLATION_M or rotation > ARM_ROTATION_RAD:
        out.append(
            f"The robot readings are wrong by {translation * 1e3:.3g} mm and {np.degrees(rotation):.3g}° per axis "
            f"(1σ), more than an arm errs ({ARM_TRANSLATION_M * 1e3:g} mm, {np.degrees(ARM_ROTATION_RAD):g}°)."
        )
    return out


def explained_rms_px(data: PointData, camera: Camera, sensor: Transform, mount: Transform, pixel_px: float) -> float:
    """The reprojection rms (px per coordinate) that detection noise (``pixel_px`` per frame) and
    reading errors of an arm's size (`ARM_TRANSLATION_M`, `ARM_ROTATION_RAD` per axis) give at the
    fit (the mean over observed pixel rows of their variance under that noise)."""
    robot = robot_jacobians(data, camera, sensor, mount)
    mask, kinds = rows(data, False)
    pixels = mask & (kinds == PIXEL)
    rotation = np.sum(robot[..., :3] ** 2, axis=-1)[pixels]
    translation = np.sum(robot[..., 3:] ** 2, axis=-1)[pixels]
    detection = (np.nan_to_num(pixel_px) ** 2 / np.broadcast_to(data.frames[:, None], pixels.shape))[pixels]
    variance = detection + rotation * ARM_ROTATION_RAD**2 + translation * ARM_TRANSLATION_M**2
    return float(np.sqrt(np.mean(variance)))


def chi2_factor(dof: int) -> float:
    """The rms ratio √(χ²/dof) that a fit exceeds by chance 0.1 % of the time (Wilson–Hilferty)."""
    k = max(dof, 1)
    return float(np.sqrt((1 - 2 / (9 * k) + CHI2_Z * np.sqrt(2 / (9 * k))) ** 3))


def reprojection_warnings(rms_px: float, explained_px: float, dof: int) -> list[str]:
    """The fit's reprojection rms against `explained_rms_px`, with the χ² bound of ``dof`` residuals."""
    if rms_px <= explained_px * chi2_factor(dof):
        return []
    return [
        f"The fit leaves {rms_px:.3g} px rms, more than detection noise and an arm's reading error together "
        f"explain ({explained_px:.3g} px): the readings, the target or the camera model do not fit the images."
    ]


def validation_warnings(held_out: pd.DataFrame) -> list[str]:
    """Poses predicted from the others farther than an arm errs (``held_out``: `validation.leave_one_out`)."""
    per_pose = held_out.groupby("pose")["error_mm"].median()
    far = per_pose[per_pose > ARM_TRANSLATION_M * 1e3]
    if far.empty:
        return []
    return [
        f"The poses disagree with each other: predicted from the other poses, {len(far)} of {len(per_pose)} "
        f"land more than an arm's error ({ARM_TRANSLATION_M * 1e3:g} mm) from where they were seen "
        f"(median {per_pose.median():.3g} mm, worst pose {far.idxmax()}: {far.max():.3g} mm)."
    ]


def relative_motions(transforms) -> np.ndarray:
    """(P, 4, 4) T_i · T_j⁻¹ for every pair i < j of (N, 4, 4) transforms."""
    t = np.asarray(transforms, float)
    i, j = np.triu_indices(len(t), 1)
    return t[i] @ np.linalg.inv(t[j])


def hand_eye_misfit(chain, views) -> tuple[float, float]:
    """How far the robot's relative motions are from the camera's under the best sensor pose:
    (rotation rad, translation m), medians over pose pairs; NaN under three usable views.

    Park's closed form, as residuals: with A = chain_i · chain_j⁻¹ and B = view_i · view_j⁻¹,
    A · sensor = sensor · B, so the rotation vectors satisfy a = R b (R fitted to all pairs by
    Kabsch) and the translations (R_A − I) t = R t_B − t_A (t by least squares). ``chain``
    (N, 4, 4) the readings as `PointData.chain`, ``views`` (N, 4, 4) each view's target_in_camera
    (NaN where it has none, `closed_forms.view_poses`)."""
    usable = np.isfinite(views).all(axis=(1, 2))
    if usable.sum() < 3:
        return float("nan"), float("nan")
    robot, camera = relative_motions(np.asarray(chain)[usable]), relative_motions(np.asarray(views)[usable])
    a, b = (Rotation.from_matrix(m[:, :3, :3]).as_rotvec() for m in (robot, camera))
    sensor, _ = Rotation.align_vectors(a, b)
    lhs = robot[:, :3, :3] - np.eye(3)
    rhs = sensor.apply(camera[:, :3, 3]) - robot[:, :3, 3]
    t = np.linalg.lstsq(lhs.reshape(-1, 3), rhs.ravel(), rcond=None)[0]
    rotation = np.linalg.norm(a - sensor.apply(b), axis=1)
    translation = np.linalg.norm(lhs @ t - rhs, axis=1)
    return float(np.median(rotation)), float(np.median(translation))


def rotation_mismatch_rad(chain, views) -> float:
    """The rotation half of `hand_eye_misfit`."""
    return hand_eye_misfit(chain, views)[0]


MOST_LIKELY = "Most likely "  # how a warning naming the reading mistake begins (`reading_warnings`)
SHIFTED = "the robot readings are shifted by one pose (each image belongs to the reading {})"


def shifted(chain, views, poses) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The readings paired with the images of the next pose id and of the one before: (chain,
    views) of the poses that have such a neighbour (a pose the detection dropped has none)."""
    poses = np.asarray(poses)
    before = np.flatnonzero(np.isin(poses + 1, poses))
    after = np.searchsorted(poses, poses[before] + 1)
    return {
        SHIFTED.format("before it"): (chain[before], views[after]),
        SHIFTED.format("after it"): (chain[after], views[before]),
    }


def reading_warnings(
    chain, views, poses, alternatives: dict[str, np.ndarray], implausible: bool = False, lens_fits: bool = True
) -> list[str]:
    """Readings whose relative rotations disagree with the images', with the cause where another
    reading agrees: ``alternatives`` (what the user may have meant -> its chain, (N, 4, 4)) and
    the one-pose shifts (`shifted`; ``poses`` the pose ids). They are tried when the readings as
    read disagree by more than `ANGLE_MISMATCH_RAD` or the fit is ``implausible`` for other
    reasons (a reordered quaternion keeps every angle between two rotations and turns only their
    axes, so its misfit can be small); of those that agree within `ANGLE_MISMATCH_RAD`, better than
    the readings as read, the one whose translations agree best is named. Without one, the readings
    are said not to match the images, unless the camera model does not fit the views (not
    ``lens_fits``): then the views' own rotations are bent and may be why."""
    chain, views = np.asarray(chain, float), np.asarray(views, float)
    as_read = rotation_mismatch_rad(chain, views)
    disagree = bool(as_read > ANGLE_MISMATCH_RAD)
    if not (disagree or implausible) or np.isnan(as_read):
        return []
    tried = {name: (other, views) for name, other in alternatives.items()} | shifted(chain, views, poses)
    scores = {name: hand_eye_misfit(*pair) for name, pair in tried.items()}
    found = {name: r for name, (r, _) in scores.items() if r <= ANGLE_MISMATCH_RAD and r < as_read}
    seen = (
        f"the rotations between poses as the robot reports them differ from those the camera sees by "
        f"{np.degrees(as_read):.3g}° (median over pose pairs; "
        f"an arm's readings by {np.degrees(ANGLE_MISMATCH_RAD):g}° at most)"
    )
    if found:
        # rotations alone cannot tell w-first from conjugated quaternions (each is the other up to
        # fixed rotations on either side, which the sensor and the mount absorb): the translations can
        name = min(found, key=lambda n: scores[n][1])
        return [f"{MOST_LIKELY}{name}: {seen}, and {np.degrees(found[name]):.3g}° read that way."]
    if disagree and lens_fits:
        return [f"The robot readings do not match the images: {seen}; are the readings shuffled between poses?"]
    return []


def lens_warnings(views: Views, camera: Camera, distortion) -> list[str]:
    """A stated camera that fits the views significantly worse than intrinsics fitted to the same
    views (`core.lens_fit.estimate`: fx, fy, cx, cy and the ``distortion`` terms session.yaml frees):
    the F statistic of the two fits' squared residuals against its 0.1 % bound (`chi2_factor`,
    the denominator's many degrees of freedom making F ≈ χ²/k), and by a lens error at least as
    large as the detection noise (`LENS_EXCESS`: with thousands of points a real lens differs
    significantly from any model, jin2023's by 0.0449 against 0.0443 px, which matters to nobody)."""
    points = sum(len(p) for p in views.pixels_px)
    free = 4 + len(distortion)
    dof = 2 * points - 6 * len(views) - free
    if len(views) < MIN_INTRINSIC_VIEWS or dof <= 0:
        return []
    try:
        refitted = estimate(views, (camera.width, camera.height), distortion)
        given = fit_given(views, camera)
    except (cv2.error, ValueError):  # ValueError: a view too small for its PnP (`core.pnp`)
        return []
    stated, own = given.rms_px**2 * points, refitted.rms_px**2 * points
    significant = own > 0 and (stated - own) / free > chi2_factor(free) ** 2 * own / dof
    if not significant or stated < LENS_EXCESS * own:
        return []
    return [
        f"The camera model does not fit the views: with the stated intrinsics each view's own pose leaves "
        f"{given.rms_px:.3g} px rms, with intrinsics fitted to these views {refitted.rms_px:.3g} px (more than "
        f"chance allows): check fx, fy, cx, cy and dist in session.yaml, or leave them out to have them estimated."
    ]


W_FIRST = "the quaternions are written w-first (qw, qx, qy, qz) where x-first (qx, qy, qz, qw) is read"
CONJUGATED = "the quaternions are conjugated (each rotation inverted, the positions as they are)"
INVERTED = "the readings are base_in_effector (the inverse) where effector_in_base is read"
DEGREES = "the joint angles are in degrees where radians are read"


def w_first(effector_in_base) -> np.ndarray:
    """(N, 4, 4) the readings had their quaternions been written w-first: the loader read
    (x, y, z, w) = (w', x', y', z'), so the meant quaternion is the read one turned back by one place
    (a quaternion's sign is the same rotation, so either of the two ``as_quat`` gives does)."""
    out = np.array(effector_in_base, float)
    read = Rotation.from_matrix(out[:, :3, :3]).as_quat()
    out[:, :3, :3] = Rotation.from_quat(np.roll(read, -1, axis=1)).as_matrix()
    return out


def pose_alternatives(effector_in_base) -> dict[str, np.ndarray]:
    """(N, 4, 4) readings given as positions and quaternions, had they been meant another way:
    w-first (`w_first`), conjugated, or the inverse transform."""
    read = np.asarray(effector_in_base, float)
    conjugated = read.copy()
    conjugated[:, :3, :3] = np.swapaxes(read[:, :3, :3], 1, 2)
    return {W_FIRST: w_first(read), CONJUGATED: conjugated, INVERTED: np.linalg.inv(read)}


def reading_alternatives(session: Session, poses) -> dict[str, np.ndarray]:
    """effector_in_base (N, 4, 4) of ``poses`` (their first row in poses.csv, the reading the
    calibration uses) under the other readings a user may have meant: the quaternion columns
    holding (w, x, y, z), conjugated or inverse readings (`pose_alternatives`), or the joint columns
    holding degrees."""
    first = session.frames.reset_index(drop=True).groupby("pose", sort=True).head(1)
    rows = dict(zip(first["pose"].astype(int), first.index))
    index = [rows[int(p)] for p in poses]
    table = session.frames.iloc[index]
    joints = joint_columns(table.columns)
    if all(c in table.columns for c in POSE_COLUMNS):
        return pose_alternatives(np.stack([session.effector_in_base[i].matrix for i in index]))
    if joints and session.robot is not None:
        robot = load_robot(str(urdf_path(session.robot.urdf, session.folder)), session.robot.frame)
        q_rad = np.radians(table[joints].to_numpy(float))
        return {DEGREES: np.stack([robot.effector_in_base(q).matrix for q in q_rad])}
    return {}


def warnings(
    data: PointData,
    camera: Camera,
    views,
    fit: Fit,
    noise: NoiseModel,
    rms_px: float,
    held_out: pd.DataFrame,
    alternatives: dict[str, np.ndarray],
    used,
    lens: list[str] = (),
) -> list[str]:
    """Every warning of one calibration (module docstring): ``data`` all detected poses, ``views``
    their target_in_camera (`closed_forms.view_poses`), ``fit`` the recommended fit on the poses of
    indices ``used``, ``rms_px`` its reprojection rms, ``held_out`` its leave-one-pose-out errors,
    ``alternatives`` effector_in_base of ``data``'s poses as `reading_alternatives` gives them,
    ``lens`` the `lens_warnings` where the camera was stated (a board's views can test it)."""
    kept = data.subset(used)
    dof = int(kept.seen.sum()) * 2 - (12 if fit.estimate_mount else 6)
    explained = explained_rms_px(kept, camera, fit.sensor, fit.mount, data.pixel_px)
    judged = [*level_warnings(noise), *reprojection_warnings(rms_px, explained, dof), *validation_warnings(held_out)]
    meant = {name: chain_of(e, data.setup) for name, e in alternatives.items()}
    causes = [*reading_warnings(data.chain, views, data.poses, meant, bool(judged or lens), not lens), *lens]
    return [*causes, *judged]  # the cause first: it says what to do
