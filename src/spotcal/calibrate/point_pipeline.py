"""One calibration of a general session: any target's points, either setup, every method side by side.

1. start: every closed form (`closed_forms`) scored by the median over poses of its pose
   reprojection rms; the best one starts the fits (one wrong reading cannot make a start look
   bad on the median). A target whose points are centroids of thresholded discs (the four-dot
   plate: points.csv carries each point's region area, ``area_px``) has its points moved from
   their images' centroids to the images of the discs' centres at the start's poses
   (`refine.centred_on_discs`, the radius recovered from the areas), so that every fit, closed
   forms included, fits images of the target's points;
2. the bad-pose rejection around the maximum-likelihood fit (`robust.reject_bad_poses`: Cauchy
   rounds, then the ML fit with the noise model, `weighting`), the mount estimated jointly
   unless it is known;
3. on the kept poses, beside the ML fit (``maximum_likelihood``): each closed form, the plain
   reprojection least squares (``reprojection_ls``) and, with 3-D points, the 3-D least squares
   (``points_3d_ls``: camera-frame point distances), each with its leave-one-pose-out errors
   (`validation`);
4. the recommended estimate (`choose`): the ML fit and the plain least squares, each with the arm
   error model its held-out poses support (`choose_arm`), compared by their held-out errors
   (paired over poses, `SIGNIFICANT`); the one that predicts significantly better, else the one
   with fewer arm-model parameters, else the ML fit. Real arms err mostly systematically (the
   same at nearby poses: joint offsets, link lengths), which the ML fit, discounting each pose's
   robot-like misfit, does not learn and the plain fit averages into the calibration: with the
   readings as reported the plain fit predicts jin2023's and kuka2's held-out poses better (0.9
   and 1.0 px median against the ML's 1.1 and 1.7 px, benchmarks/real.py), and where a planted
   arm error is all its lead it is the wrong choice (twin: the arm model then modelled the error
   into the plain fit's answer, docs/calibration.md). Once each has its arm model, the ML fit is
   the efficient one when the rest of the arm's error is independent from pose to pose, as the
   noise model says;
5. its 1σ: the cluster-robust sandwich (`uncertainty.covariance`), valid for either fit, with a
   bootstrap check.

With a 3-D camera, its points are first brought to the target's scale (`to_target_scale`: 3-D
cameras' depth scales are off by ~0.1 %, jin2023's by 0.15 %, which would otherwise read as a
1.5 mm error at 1 m); with ``depth`` the ML fit also fits their depths with a level of their own
(`weighting.DepthNoiseModel`): only the depth, since a 3-D camera's lateral position of a point
comes from the same pixel the detector measured (for jin2023's camera the 3-D points are exactly
pixel ray × depth), so fitting x and y as well would count the same information twice.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from ..core.camera import Camera
from ..core.errors import SessionError
from ..core.transforms import Transform
from .arm import ORDER, PLAIN, WHAT, meaning, pose_changes, start
from .closed_forms import HAND_EYE, MIN_VIEW_POINTS, MIN_VIEWS, closed_forms, view_poses
from .plausibility import scale_warning
from .points import Estimate, PointData
from .refine import (
    Fit,
    Linearised,
    camera_points,
    centred_on_discs,
    local_error,
    perturbed,
    points_in_parent,
    project,
    refine,
)
from .robust import reject_bad_poses
from .uncertainty import (
    COVERAGE_RANGE,
    REGION,
    WIDE,
    bootstrap,
    covariance,
    coverage,
    covering,
    growth_factor,
    held_out_mahalanobis,
    sigma_components,
)
from .validation import Estimator, headline, leave_one_out, leave_one_out_each, noise_fixed_refit, reprojection_rms_px
from .weighting import NoiseModel, estimate_noise, fit_with_noise

RECOMMENDED = "maximum_likelihood"
REPROJECTION = "reprojection_ls"
POINTS_3D = "points_3d_ls"
FITS = (RECOMMENDED, REPROJECTION)  # the fits every calibration has, one of them the answer


HAND_EYE_LOO_POSES = 60  # calibrateHandEye's leave-one-pose-out up to this many poses (`unvalidated`)
SIGNIFICANT = 2.0  # paired t of the held-out errors: one-sided ~2 % chance under the ML's model


@dataclass(frozen=True)
class PointCalibration:
    session: str
    data: PointData  # the poses used (after rejection), in pose order, 3-D points at the target's scale
    estimates: dict[str, Estimate]  # by method name, the recommended one included
    rms_px: dict[str, float]  # reprojection rms of all detected points of the used poses
    held_out: dict[str, pd.DataFrame]  # each method's leave-one-pose-out errors (`validation.leave_one_out`)
    method: str  # the recommended one (`choose`)
    choice: dict  # why: the paired comparison of the ML and plain fits' held-out errors, each with its arm model
    fit: Fit  # the recommended estimate's fit (its covariance and bootstrap)
    covariance: np.ndarray
    bootstrap: dict
    rejected: list[dict]  # {pose, reason}
    estimate_mount: bool
    noise: NoiseModel  # the levels the ML fit weighted the poses with
    depth_scale: float | None  # the factor the 3-D points were scaled by (None without 3-D points)
    views: np.ndarray  # (N, 4, 4) every detected pose's target_in_camera (`closed_forms.view_poses`) as detected
    disc_radius_m: float | None = None  # the discs' radius the centroid-to-centre move used (None: no move)
    arm: dict | None = None  # calibration.json's ``arm_model`` (`arm_document`)
    coverage: dict | None = None  # the share of held-out points in the predicted 68 % region (`uncertainty`)
    inflation: dict | None = None  # how the 1σ was grown: {factor, covering} (docs/calibration.md)
    unvalidated: dict | None = None  # method -> why it has no leave-one-pose-out errors (`unvalidated`)

    @property
    def recommended(self) -> Estimate:
        return self.estimates[self.method]

    @property
    def validation(self) -> pd.DataFrame:
        return self.held_out[self.method]


def pose_rms(table: pd.DataFrame) -> pd.Series:
    """Each held-out pose's RMS pixel error (`validation.leave_one_out`'s table)."""
    return table.groupby("pose")["error_px"].apply(lambda e: float(np.sqrt(np.mean(e**2))))


def paired_t(first: pd.DataFrame, second: pd.DataFrame) -> float:
    """The paired t, over poses, of the first's held-out RMS pixel errors minus the second's:
    positive where the second predicts the held-out poses better."""
    difference = (pose_rms(first) - pose_rms(second)).to_numpy()
    return float(difference.mean() / (difference.std(ddof=1) / np.sqrt(len(difference))))


def choose(arms: dict[str, ArmChoice]) -> tuple[str, dict]:
    """The estimator, each of ``maximum_likelihood`` and ``reprojection_ls`` with its own arm model
    (`choose_arm`): the one whose pair predicts the held-out poses better by paired t over poses
    beyond `SIGNIFICANT`; where neither does, the pair with fewer arm-model parameters, and at an
    equal count the ML fit (the efficient estimator once the arm's systematic error is modelled)."""
    pairs = {name: arms[name] for name in FITS}
    t = paired_t(*(a.held_out[a.name] for a in pairs.values()))
    sizes = {name: a.parameters for name, a in pairs.items()}
    if abs(t) > SIGNIFICANT:
        name = REPROJECTION if t > 0 else RECOMMENDED
    else:
        name = REPROJECTION if sizes[REPROJECTION] < sizes[RECOMMENDED] else RECOMMENDED
    return name, {
        "rule": f"each of {RECOMMENDED} and {REPROJECTION} with its own arm model; the pair that predicts the "
        f"held-out poses better with |paired t| > {SIGNIFICANT}, else the one with fewer arm-model parameters, "
        f"at an equal count {RECOMMENDED}",
        "paired_t": t,
        "arm_models": {n: a.name for n, a in pairs.items()},
        "arm_parameters": sizes,
        "arm_tests": {n: {m: test["paired_t"] for m, test in a.tests.items()} for n, a in pairs.items()},
        "loo": {n: headline(a.held_out[a.name]) for n, a in pairs.items()},
        "held_out_rms_px": {
            n: float(np.sqrt(np.mean(pose_rms(a.held_out[a.name]).to_numpy() ** 2))) for n, a in pairs.items()
        },
        "why": _why_estimator(name, pairs, t),
    }


def _why_estimator(name: str, pairs: dict[str, ArmChoice], t: float) -> str:
    """One sentence: which (estimator, arm model) pair was taken over the other, and by what."""
    other = next(n for n in pairs if n != name)
    chosen, against = (f"{n} with the {pairs[n].name} arm model" for n in (name, other))
    if abs(t) > SIGNIFICANT:
        return f"{chosen} predicts the held-out poses better than {against} (paired t over poses {t:.2f})"
    sizes = {n: pairs[n].parameters for n in pairs}
    reason = (
        f"it has fewer arm-model parameters ({sizes[name]} against {sizes[other]})"
        if sizes[name] < sizes[other]
        else f"at {sizes[name]} arm-model parameters each it is the efficient estimator"
    )
    return (
        f"{chosen} and {against} predict the held-out poses equally well (paired t over poses {t:.2f}, "
        f"|t| <= {SIGNIFICANT}); {name} is taken because {reason}"
    )


def to_target_scale(data: PointData, views) -> tuple[PointData, float | None]:
    """``data`` with its 3-D points scaled to the target's stated geometry: by the median, over
    measured points, of the depth each view's own PnP pose (`closed_forms.view_poses`) gives
    over the measured depth."""
    if not data.located.any():
        return data, None
    usable = np.isfinite(views).all(axis=(1, 2))
    in_camera = points_in_parent(np.where(usable[:, None, None], views, np.eye(4)), np.eye(4), data.target_points_m)
    measured = data.located & usable[:, None]
    scale = float(np.median(in_camera[..., 2][measured] / data.points_in_camera_m[..., 2][measured]))
    return replace(data, points_in_camera_m=data.points_in_camera_m * scale), scale


def pose_rms_px(data: PointData, camera: Camera, sensor: Transform, mount: Transform) -> np.ndarray:
    """(N,) each pose's reprojection rms under (sensor, mount), px per coordinate."""
    points = points_in_parent(data.chain, mount.matrix, data.target_points_m)
    squares = (project(sensor.matrix, points, camera) - data.pixels_px) ** 2
    return np.sqrt(np.nanmean(squares.reshape(len(data), -1), axis=1))


def best_start(candidates: dict[str, Estimate], data: PointData, camera: Camera) -> Estimate:
    """The candidate with the smallest median pose reprojection rms (ties: the first by name)."""
    scores = {name: float(np.median(pose_rms_px(data, camera, e.sensor, e.mount))) for name, e in candidates.items()}
    return candidates[min(sorted(scores), key=scores.get)]


def points_3d_fit(
    data: PointData, sensor: Transform, mount: Transform, estimate_mount: bool
) -> tuple[Transform, Transform]:
    """Least squares of the camera-frame distances between measured and modelled points (m)."""
    located = data.located
    measured = data.points_in_camera_m[located]

    def residuals(x):
        moved_mount = perturbed(mount.matrix, x[6:12]) if estimate_mount else mount.matrix
        in_camera = camera_points(
            perturbed(sensor.matrix, x[:6]), points_in_parent(data.chain, moved_mount, data.target_points_m)
        )
        return (in_camera[located] - measured).ravel()

    x = least_squares(residuals, np.zeros(12 if estimate_mount else 6), method="lm", x_scale=1e-3).x
    found_mount = perturbed(mount.matrix, x[6:12]) if estimate_mount else mount.matrix
    return (
        Transform.from_matrix(perturbed(sensor.matrix, x[:6]), sensor.child, sensor.parent),
        Transform.from_matrix(found_mount, mount.child, mount.parent),
    )


def unvalidated(poses: int) -> dict[str, str]:
    """The closed forms left without leave-one-pose-out at ``poses`` poses, each with the reason."""
    if poses <= HAND_EYE_LOO_POSES:
        return {}
    reason = (
        f"not validated: OpenCV's calibrateHandEye pairs every two poses, so that its leave-one-pose-out costs "
        f"poses cubed; done up to {HAND_EYE_LOO_POSES} poses, this session has {poses}"
    )
    return dict.fromkeys(HAND_EYE, reason)


def _estimators(
    used: PointData, camera: Camera, estimates: dict[str, Estimate], stated, views, fits: tuple[Fit, Fit], noise
) -> dict[str, Estimator]:
    """How each method refits on a subset of the used poses (for its leave-one-pose-out errors);
    ``fits``: the plain and the ML fit."""
    plain, fit = fits

    def closed(name):
        def estimate(subset: PointData):
            found = closed_forms(subset, camera, stated, views[np.searchsorted(used.poses, subset.poses)], [name])
            if name not in found:
                raise ValueError(f"{name} fails without one of the poses")
            return found[name].sensor, found[name].mount

        return estimate

    def three_d(subset: PointData):
        start = estimates[POINTS_3D]
        return points_3d_fit(subset, start.sensor, start.mount, fit.estimate_mount)

    skipped = {REPROJECTION, POINTS_3D, RECOMMENDED, *unvalidated(len(used))}
    out = {name: closed(name) for name in estimates if name not in skipped}
    out[REPROJECTION] = Linearised.at(plain, used, camera).refit
    out[RECOMMENDED] = noise_fixed_refit(used, camera, fit, noise)
    if POINTS_3D in estimates:
        out[POINTS_3D] = three_d
    return out


def arm_refit(data: PointData, camera: Camera, fit: Fit, noise: NoiseModel) -> Estimator:
    """``fit``'s estimator (plain or ML, with its arm model; on ``data``) redone on other poses from ``fit``."""
    if fit.weights is not None:
        return noise_fixed_refit(data, camera, fit, noise)
    return Linearised.at(fit, data, camera).refit


@dataclass(frozen=True)
class ArmChoice:
    """Every arm error model tried (`arm`) with one estimator: fits, held-out errors, tests."""

    estimator: str  # maximum_likelihood or reprojection_ls
    name: str  # the chosen one
    fits: dict[str, Fit]
    held_out: dict[str, pd.DataFrame]
    tests: dict[str, dict]  # name -> {against, paired_t}: the sequence of paired tests that chose
    skipped: dict[str, str]  # name -> why it could not be fitted

    @property
    def fit(self) -> Fit:
        return self.fits[self.name]

    @property
    def parameters(self) -> int:
        """The chosen arm model's parameter count (0 for plain)."""
        return 0 if self.fit.arm is None else self.fit.arm.size


def choose_arm(used: PointData, camera: Camera, fit: Fit, noise: NoiseModel, plain_held_out) -> ArmChoice:
    """The arm error model (`arm.ORDER`, simplest first) of the estimator ``fit`` (plain or ML)
    (``plain_held_out``: its held-out errors without one): each richer model is fitted jointly,
    validated by leave-one-pose-out through its own correction, and taken only where it predicts
    the held-out poses better than the one chosen so far by paired t > `SIGNIFICANT`."""
    fits, held_out, tests, skipped, best = {PLAIN: fit}, {PLAIN: plain_held_out}, {}, {}, PLAIN
    for name in ORDER[1:]:
        try:
            zero = start(name, used, fit.estimate_mount)
            if fit.weights is None:
                found = refine(used, camera, fit.sensor, fit.mount, fit.estimate_mount, arm=zero)
            else:
                found = fit_with_noise(
                    used, camera, fit.sensor, fit.mount, fit.estimate_mount, noise, fit.depth, arm=zero
                )
            table = leave_one_out(used, camera, arm_refit(used, camera, found, noise))
        except (np.linalg.LinAlgError, ValueError) as error:
            skipped[name] = str(error)
            continue
        fits[name], held_out[name] = found, table
        tests[name] = {"against": best, "paired_t": paired_t(held_out[best], table)}
        if tests[name]["paired_t"] > SIGNIFICANT:
            best = name
        elif name == "affine":
            break  # the orientation terms only on top of the positions' (the rest of `arm.ORDER`)
    return ArmChoice(REPROJECTION if fit.weights is None else RECOMMENDED, best, fits, held_out, tests, skipped)


def fitted_model(fit: Fit, covariance: np.ndarray) -> dict:
    """One arm model's fit: its parameters with their 1σ (none for plain) and the sensor pose it gives."""
    sensor = {fit.sensor.name: fit.sensor.matrix}
    if fit.arm is None:
        return {"parameters": {}, "sigma": {}, **sensor}
    sigma = np.sqrt(np.diag(covariance)[-fit.arm.size :])
    return {"parameters": fit.arm.parameters(), "sigma": fit.arm.sigmas(sigma), **sensor}


def arm_document(choice: ArmChoice, covariances: dict[str, np.ndarray], used: PointData, plain_factor=1.0) -> dict:
    """calibration.json's ``arm_model``: the chosen model, its parameters and their 1σ, why it was
    chosen, the leave-one-pose-out errors with it and without (plain), every model tried (its
    held-out errors, test, parameters with their 1σ and sensor pose), the target's scale with its
    1σ, what the correction does at each of the ``used`` poses beside their held-out errors with
    and without it, the plain answer (for the readings as reported, its 1σ grown by
    ``plain_factor``) and what it means."""
    fit = choice.fit
    chosen = fitted_model(fit, covariances[choice.name])
    corrected = used.effector_in_base if fit.arm is None else fit.arm.readings(used)
    changes = pose_changes(used.poses, used.effector_in_base, corrected)
    with_, without = (pose_rms(choice.held_out[name]) for name in (choice.name, PLAIN))
    for row in changes:
        row["loo_px_with"], row["loo_px_without"] = float(with_[row["pose"]]), float(without[row["pose"]])
    plain = choice.fits[PLAIN]
    loo_with, loo_without = headline(choice.held_out[choice.name]), headline(choice.held_out[PLAIN])
    out = {
        "name": choice.name,
        "what": WHAT[choice.name],
        "rule": f"the simplest of {', '.join(ORDER)} unless a richer one predicts the held-out poses better "
        f"than the one chosen so far with paired t > {SIGNIFICANT}",
        "parameters": chosen["parameters"],
        "sigma": chosen["sigma"],
        "why": why_chosen(choice),
        "loo_with": loo_with,
        "loo_without": loo_without,
        "models": {
            name: {
                "what": WHAT[name],
                **headline(table),
                **choice.tests.get(name, {}),
                **fitted_model(choice.fits[name], covariances[name]),
            }
            for name, table in choice.held_out.items()
        },
        "skipped": choice.skipped,
        "per_pose": changes,
        "largest_shift_mm": max(row["shift_mm"] for row in changes),
        "largest_turn_deg": max(row["turn_deg"] for row in changes),
        "meaning": meaning(
            choice.name, changes, loo_with, loo_without, fit.arm.scale if choice.name == "target_scale" else 1.0
        ),
        "plain": {
            plain.sensor.name: plain.sensor.matrix,
            plain.mount.name: plain.mount.matrix,
            "uncertainty": sigma_components(covariances[PLAIN] * plain_factor**2),
            "inflation": {"factor": plain_factor},
            "what": "the answer for the readings as the arm reports them (export/camera_pose.yaml and the other "
            "export files), its 1σ the fit's own sandwich times the factor its held-out errors exceed what it "
            "predicts by (as the recommended answer's, docs/calibration.md); the recommended answer holds for readings "
            "corrected by this model",
        },
    }
    if "target_scale" in choice.fits:
        scaled = choice.fits["target_scale"]
        out["target_scale"] = {
            "value": scaled.arm.scale,
            "sigma": float(np.sqrt(covariances["target_scale"][-1, -1])),
            "what": "fitted with the target_scale model, whether chosen or not",
        }
    return out


def why_chosen(choice: ArmChoice) -> str:
    """One sentence: the test that chose the estimator's model, or that no richer one passed."""
    tried = ", ".join(f"{name} t = {test['paired_t']:.2f}" for name, test in choice.tests.items())
    skipped = "".join(f"; {name} not fitted: {why}" for name, why in choice.skipped.items())
    if choice.name != PLAIN:
        against = choice.tests[choice.name]["against"]
        return (
            f"with {choice.estimator}, {choice.name} predicts the held-out poses better than {against} "
            f"(paired t over poses: {tried}{skipped})"
        )
    return (
        f"with {choice.estimator}, no model predicts the held-out poses better than the readings as reported "
        f"by paired t > {SIGNIFICANT} ({tried}{skipped})"
    )


def calibrate_points(
    session: str,
    data: PointData,
    camera: Camera,
    mount: Transform | None = None,
    mount_known: bool = False,
    dropped=(),
    bootstrap_samples: int = 200,
    depth: bool = False,
    path="points.csv",
    disc_radius_m: float | None = None,
) -> PointCalibration:
    """Every method, the recommended estimate, its 1σ and everyone's leave-one-pose-out errors
    (module docstring). ``mount``: the target's stated mount, used as given when ``mount_known``,
    else one more start; ``depth``: the ML fit uses a 3-D camera's depths too; ``path``: the
    observations' file, named when there are too few usable views. The points are taken for
    disc centroids and moved to the discs' centres (`refine.centred_on_discs`) when ``data``
    carries their region areas (``areas_px``) or ``disc_radius_m`` gives the discs' radius."""
    detected_views = views = view_poses(data, camera)
    data, depth_scale = to_target_scale(data, views)
    stated = mount if mount_known else None
    candidates = closed_forms(data, camera, stated, views)
    if not candidates:
        raise SessionError(
            path,
            f"calibration needs at least {MIN_VIEWS} poses with {MIN_VIEW_POINTS} or more target points "
            "detected, in views OpenCV's hand-eye solvers accept",
        )
    if mount is not None and not mount_known:
        candidates |= {f"{n}, stated mount": Estimate(n, e.sensor, mount, e.poses_used) for n, e in candidates.items()}
    start = best_start(candidates, data, camera)
    radius_m = None
    if data.areas_px is not None or disc_radius_m is not None:
        data, radius_m = centred_on_discs(data, camera, start.sensor, start.mount, disc_radius_m)
        views = view_poses(data, camera)
    estimate_mount = not mount_known
    pixel_px = 0.0 if np.isnan(data.pixel_px) else data.pixel_px
    kept, rejected, ml, noise = reject_bad_poses(
        data, camera, start.sensor, start.mount, estimate_mount, pixel_px, depth and bool(data.located.any())
    )
    used, used_views = data.subset(kept), views[kept]
    plain = refine(used, camera, ml.sensor, ml.mount, estimate_mount)
    estimates = closed_forms(used, camera, stated, used_views)
    estimates[REPROJECTION] = Estimate(REPROJECTION, plain.sensor, plain.mount, used.poses.tolist())
    estimates[RECOMMENDED] = Estimate(RECOMMENDED, ml.sensor, ml.mount, used.poses.tolist())
    if used.located.any():
        found = points_3d_fit(used, ml.sensor, ml.mount, estimate_mount)
        estimates[POINTS_3D] = Estimate(POINTS_3D, *found, used.poses[used.located.any(axis=1)].tolist())
    held_out = leave_one_out_each(
        used, camera, _estimators(used, camera, estimates, stated, used_views, (plain, ml), noise)
    )
    arms_of = {name: choose_arm(used, camera, f, noise, held_out[name]) for name, f in zip(FITS, (ml, plain))}
    method, choice = choose(arms_of)
    arms = arms_of[method]
    fit = arms.fit
    if fit.arm is not None:
        estimates[method] = Estimate(method, fit.sensor, fit.mount, used.poses.tolist())
        held_out[method] = arms.held_out[arms.name]
    covariances = {name: covariance(f) for name, f in arms.fits.items()}
    cov, grown = covering(covariances[arms.name], fit.sensor, _equally_good(arms, covariances))
    # the levels the misfit leaves once the arm model took its part: what a held-out pose then errs by
    predicting = noise if fit.arm is None else estimate_noise(used, camera, fit, pixel_px, fit.depth)[1]
    distances = held_out_mahalanobis(used, camera, fit, predicting, held_out[method])
    factor = growth_factor(distances)
    rms_px = {name: reprojection_rms_px(e, used, camera) for name, e in sorted(estimates.items())}
    if fit.arm is not None:
        rms_px[method] = reprojection_rms_px(estimates[method], fit.arm.apply(used), camera)
    return PointCalibration(
        session=session,
        data=used,
        estimates=dict(sorted(estimates.items())),
        rms_px=rms_px,
        held_out=held_out,
        method=method,
        choice=choice,
        fit=fit,
        covariance=cov * factor**2,
        bootstrap=bootstrap(used, camera, fit, bootstrap_samples),
        rejected=sorted([*dropped, *rejected], key=lambda r: r["pose"]),
        estimate_mount=estimate_mount,
        noise=noise,
        depth_scale=depth_scale,
        views=detected_views,
        disc_radius_m=radius_m,
        arm=arm_document(arms, covariances, used, _plain_factor(used, camera, arms, noise)),
        coverage={
            "region": REGION,
            "share": coverage(distances),
            "share_reported": coverage(distances, factor),
            "share_95": coverage(distances, factor, WIDE),
            "range": list(COVERAGE_RANGE),
            "points": len(distances),
            "noise_model": predicting.to_dict(),
        },
        inflation={"factor": factor, "covering": grown},
        unvalidated={name: why for name, why in unvalidated(len(used)).items() if name in estimates},
    )


SCALE_WARNING = (3.0, 0.002)  # the target's scale is named when off 1 by more than 3σ and 0.2 %


def scale_warnings(calibration: PointCalibration, target_type: str) -> list[str]:
    """The sentence naming the target's scale (`plausibility.scale_warning`, worded for
    ``target_type``) where the arm's translations measure it off 1 beyond `SCALE_WARNING`."""
    scale = (calibration.arm or {}).get("target_scale")
    if scale and abs(scale["value"] - 1) > max(SCALE_WARNING[0] * scale["sigma"], SCALE_WARNING[1]):
        return [scale_warning(target_type, scale["value"], scale["sigma"])]
    return []


def plain_warnings(calibration: PointCalibration) -> list[str]:
    """The sentence saying how far the answer for the readings as reported (the export's) lies
    from the recommended one, for corrected readings, where that is beyond the plain answer's 1σ
    in any axis: the arm's own error a user of the raw readings carries."""
    plain = (calibration.arm or {}).get("plain")
    if calibration.arm is None or calibration.arm["name"] == PLAIN or not plain:
        return []
    sensor = calibration.recommended.sensor
    found = Transform.from_matrix(np.asarray(plain[sensor.name]), sensor.child, sensor.parent)
    apart_mm = 1e3 * np.abs(found.translation_m - sensor.translation_m)
    sigma_mm = np.asarray(plain["uncertainty"]["translation_mm"])
    if np.all(apart_mm <= sigma_mm):
        return []
    turn_deg = float(np.degrees(np.linalg.norm(local_error(found, sensor)[:3])))
    return [
        f"The answer for the arm's readings as reported (export/camera_pose.yaml) lies "
        f"{np.linalg.norm(apart_mm):.1f} mm and {turn_deg:.2f}° from the answer for readings corrected by the "
        f"{calibration.arm['name']} arm model, beyond its 1σ ({', '.join(f'{v:.2f}' for v in sigma_mm)} mm): that "
        "is the arm's own error at these poses; with raw readings expect errors of that size away from them, or "
        "correct each reading (export/arm_correction.yaml, spotcal correct-pose) and use the corrected answer"
    ]


def coverage_warnings(calibration: PointCalibration) -> list[str]:
    """Plain sentences for calibration.json's ``warnings``: a 1σ that the held-out poses do not
    bear out (the share of their points in the predicted 68 % region)."""
    cover = calibration.coverage
    if cover is None:
        return []
    low, high = cover["range"]
    share, wide = cover["share_reported"], cover["share_95"]
    if share > high and wide < 0.95:
        return [
            f"The held-out poses do not err as a Gaussian: {share:.0%} of their points fall inside the "
            f"{cover['region']:.0%} region the 1σ and the noise model predict ({low:.0%}-{high:.0%} expected) but "
            f"only {wide:.0%} inside the 95 % region: most poses are predicted better than the noise model says and "
            "a few much worse (the arm errs more at some poses than at others): the 1σ is a typical pose's, not a "
            "bound"
        ]
    if share > high:
        return [
            f"The 1σ is cautious: {share:.0%} of the held-out points fall inside the {cover['region']:.0%} region it "
            f"predicts ({low:.0%}-{high:.0%} expected): the noise model's levels are larger than what the held-out "
            "poses err by"
        ]
    return []


def _plain_factor(used: PointData, camera: Camera, arms: ArmChoice, noise: NoiseModel) -> float:
    """The factor the plain answer's 1σ grows by (`uncertainty.growth_factor`) where its own held-out
    errors exceed what it predicts: the answer exported for the readings as reported must not
    claim the precision of the corrected one (1.0 where the plain model is the chosen one: its
    factor is the recommended answer's own)."""
    if arms.name == PLAIN:
        return 1.0
    distances = held_out_mahalanobis(used, camera, arms.fits[PLAIN], noise, arms.held_out[PLAIN])
    return growth_factor(distances)


def _equally_good(arms: ArmChoice, covariances: dict) -> list[tuple]:
    """(name, sensor, covariance) of the arm models that predict the held-out poses as well as the
    chosen one (neither better nor worse by paired t beyond `SIGNIFICANT`)."""
    chosen = arms.held_out[arms.name]
    return [
        (name, arms.fits[name].sensor, covariances[name])
        for name, table in arms.held_out.items()
        if name != arms.name and abs(paired_t(chosen, table)) <= SIGNIFICANT
    ]


def point_uncertainty(calibration: PointCalibration) -> dict:
    """The 1σ reported next to the result (sensor, and the mount where estimated), with its bootstrap check."""
    fit = calibration.fit
    weighted = "weighted by the noise model" if fit.weights is not None else "unweighted"
    model = f"cluster-robust Jacobian sandwich (per pose, CR3) of the {weighted} fit; "
    model += f"rotation about {fit.sensor.parent} axes"
    inflation = calibration.inflation or {"factor": 1.0, "covering": []}
    if inflation["covering"]:
        model += "; grown to cover " + ", ".join(c["estimator"] for c in inflation["covering"])
        model += ", which predict the held-out poses as well and disagree by more than both 1σ"
    if inflation["factor"] > 1:
        model += (
            f"; times {inflation['factor']:.2f}, the factor the held-out errors exceed what the 1σ and the noise"
            f" model predict by (a {REGION:.0%} region holding {REGION:.0%} of the held-out points)"
        )
    out = {
        **sigma_components(calibration.covariance),
        "model": model,
        "bootstrap": calibration.bootstrap,
        "noise_model": calibration.noise.to_dict(),
        "inflation": inflation,
    }
    if calibration.estimate_mount:
        out[fit.mount.name] = sigma_components(calibration.covariance[6:, 6:])
    return out
