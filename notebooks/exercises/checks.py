"""Check cells of the lab exercises: each check runs the student's answer on made-up data whose
right answer is known, and says what is wrong when it is not right.

The data come from the library's own models (spotcal.session Camera/Plate, spotcal.core.transforms,
cv2.projectPoints), so a check is only as strict as the thesis's geometry.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from spotcal.core.camera import Camera
from spotcal.core.transforms import Transform
from spotcal.detect.segment import find_regions
from spotcal.detect.threshold import box_mask, to_hsv
from spotcal.localise.thesis import weighted_mean
from spotcal.session.model import Detection, Plate

CAMERA, PLATE = Camera(), Plate()


@dataclass
class Verdict:
    passed: bool
    message: str

    def __repr__(self) -> str:
        return ("Correct! " if self.passed else "Not yet: ") + self.message

    def _repr_html_(self) -> str:
        colour = "#1a7f37" if self.passed else "#b3261e"
        return f"<p style='color:{colour};font-weight:bold'>{repr(self)}</p>"


def _guarded(check):
    """A crash in the student's code is a verdict too, not a traceback that stops the notebook."""

    def run(answer, *args, **kwargs):
        try:
            return check(answer, *args, **kwargs)
        except NotImplementedError:
            return Verdict(False, "the answer cell still raises NotImplementedError.")
        except Exception as exc:  # noqa: BLE001 - any error in the answer is reported to the student
            return Verdict(False, f"your code raised {type(exc).__name__}: {exc}")

    run.__doc__ = check.__doc__
    return run


def random_plate_in_camera(rng, distance_m=(0.4, 1.2), tilt_deg=35.0) -> Transform:
    """A plate facing the camera (its z towards it), turned at random about its normal, in view."""
    spin = Rotation.from_euler("z", rng.uniform(0, 360), degrees=True)
    tilt = Rotation.from_rotvec(np.r_[rng.normal(size=2), 0] / np.sqrt(2) * np.radians(rng.uniform(0, tilt_deg)))
    facing = Rotation.from_euler("x", 180, degrees=True)  # plate z against the optical axis
    z = rng.uniform(*distance_m)
    xy = rng.uniform(-0.15, 0.15, size=2) * z
    return Transform.from_rotation_translation((facing * tilt * spin).as_matrix(), [*xy, z], "plate", "camera")


def project_dots(plate_in_camera: Transform, camera: Camera = CAMERA, plate: Plate = PLATE) -> np.ndarray:
    """Dots 1..4 in distorted image pixels (4 x 2)."""
    px, _ = cv2.projectPoints(
        plate.dots_in_plate_m, plate_in_camera.rvec, plate_in_camera.translation_m, camera.matrix, camera.dist_coeffs
    )
    return px.reshape(4, 2)


# --- exercise 1: HSV thresholds for new lighting (thesis §3.1.1, Table 3) ---------------------

DIM_DOTS_PX = np.array([[300.0, 240.0], [340.0, 200.0], [380.0, 240.0], [340.0, 280.0]])
_DIM = {"green": (90, 150, 62), "red": (2, 190, 58), "robot": (6, 210, 205), "belt": (100, 60, 40)}


def _hsv8(h_deg, s, v):
    return (int(round(h_deg / 2)), s, v)


def dim_lab_frame(seed: int = 0) -> np.ndarray:
    """A frame under dim, warm light: dark dots, a bright red robot part, a bluish belt (BGR)."""
    rng = np.random.default_rng(seed)
    hsv = np.zeros((480, 640, 3), np.uint8)
    hsv[:] = _hsv8(30, 25, 22)
    cv2.rectangle(hsv, (0, 380), (639, 479), _hsv8(*_DIM["belt"]), -1)
    cv2.rectangle(hsv, (470, 120), (482, 134), _hsv8(*_DIM["robot"]), -1)  # dot-sized, but bright
    for i, (u, v) in enumerate(DIM_DOTS_PX):
        colour = _DIM["red"] if i == 0 else _DIM["green"]
        cv2.circle(hsv, (int(u), int(v)), 7, _hsv8(*colour), -1, lineType=cv2.LINE_8)
    bgr = cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR).astype(float)
    return np.clip(bgr + rng.normal(0, 2.0, bgr.shape), 0, 255).astype(np.uint8)


def regions_found(detection: Detection, image_bgr: np.ndarray):
    """(green, red) regions after thresholding and the size filter, as the detect stage finds them."""
    hsv = to_hsv(image_bgr)
    return tuple(
        find_regions(box_mask(hsv, getattr(detection, c)), detection.min_size, detection.max_size)
        for c in ("green", "red")
    )


@_guarded
def check_thresholds(detection: Detection) -> Verdict:
    """Exactly three green regions on the green dots and one red region on the red dot."""
    if not isinstance(detection, Detection):
        return Verdict(False, "give a spotcal.session.Detection (with HSVBox green and red).")
    for seed in range(3):
        green, red = regions_found(detection, dim_lab_frame(seed))
        found = (len(green.centroids), len(red.centroids))
        if found != (3, 1):
            return Verdict(False, f"frame {seed}: {found[0]} green and {found[1]} red regions, expected 3 and 1.")
        if not (_near(green.centroids, DIM_DOTS_PX[1:]) and _near(red.centroids, DIM_DOTS_PX[:1])):
            return Verdict(False, f"frame {seed}: the regions are not on the dots (a robot part or the belt passes).")
    return Verdict(True, "three green dots and the red one, and nothing else, in every frame.")


def _near(found_px, expected_px, tol_px=1.5) -> bool:
    distance = np.linalg.norm(found_px[:, None, :] - expected_px[None, :, :], axis=2)
    return bool(np.all(distance.min(axis=0) < tol_px))


# --- exercise 2: numbering the dots (eq. 5-7) --------------------------------------------------


@_guarded
def check_numbering(number, trials: int = 200) -> Verdict:
    """``number(red_px, greens_px)`` -> indices of the greens that are dots 2, 3, 4."""
    rng = np.random.default_rng(5)
    for trial in range(trials):
        dots = project_dots(random_plate_in_camera(rng))
        shuffle = rng.permutation(3)
        order = np.asarray(number(dots[0], dots[1:][shuffle])).astype(int).ravel()
        got = shuffle[order] + 2 if order.shape == (3,) else order
        if not np.array_equal(got, [2, 3, 4]):
            return Verdict(
                False,
                f"view {trial}: your order gives dots {got.tolist()} where 2, 3, 4 was right. "
                "Counter-clockwise is seen from the camera, and image v points down.",
            )
    return Verdict(True, f"all {trials} random views numbered as the plate frame (Fig. 7) numbers them.")


# --- exercise 3: the weighted average over the frames of a pose (eq. 33-34) ---------------------


@_guarded
def check_weighted_average(average) -> Verdict:
    """``average(xyz_m (n x 3), g (n,))`` -> (X, Y, Z in metres, the pose's error max g)."""
    rng = np.random.default_rng(34)
    for trial in range(20):
        n = int(rng.integers(3, 31))
        g = rng.uniform(0.01, 2.0, n)
        xyz = np.array([0.1, -0.05, 1.1]) + rng.normal(0, 0.01, (n, 3)) * np.sqrt(g)[:, None]
        got_xyz, got_error = average(xyz, g)
        want_xyz = weighted_mean(xyz, g)
        if not np.allclose(np.asarray(got_xyz, float).ravel(), want_xyz, atol=1e-12):
            return Verdict(
                False, f"trial {trial}: X, Y, Z = {np.round(got_xyz, 6)}, eq. 34 gives {np.round(want_xyz, 6)}."
            )
        if not np.isclose(float(got_error), g.max()):
            return Verdict(False, f"trial {trial}: the error is {got_error}, the thesis takes max g = {g.max():.4f}.")
    return Verdict(True, "eq. 34 with q = 1/g, and the pose's error max g.")


# --- exercise 4: the plate pose by PnP (thesis §4.1, Appendix B) --------------------------------


@_guarded
def check_plate_pose(solve, trials: int = 50) -> Verdict:
    """``solve(dots_px (4 x 2), camera, plate)`` -> Transform plate_in_camera, within 0.1 mm and 0.01°."""
    rng = np.random.default_rng(41)
    for trial in range(trials):
        truth = random_plate_in_camera(rng)
        got = solve(project_dots(truth), CAMERA, PLATE)
        if not isinstance(got, Transform) or (got.child, got.parent) != ("plate", "camera"):
            name = got.name if isinstance(got, Transform) else type(got).__name__
            return Verdict(False, f"return a Transform named plate_in_camera, not {name}.")
        dt_m, da_deg = truth.distance_to(got)
        if dt_m > 1e-4 or da_deg > 0.01:
            return Verdict(
                False,
                f"view {trial}: {dt_m * 1000:.2f} mm and {da_deg:.3f}° from the true pose "
                "(distortion? an inverted pose? a mirrored solution?).",
            )
    return Verdict(True, f"{trials} random views within 0.1 mm and 0.01° of the true plate_in_camera.")


def pnp_error_table(methods: dict, noise_px: float = 0.3, views: int = 200, seed: int = 7):
    """Median and 95th-percentile error of PnP flags on the same noisy views (the comparison to discuss)."""
    import pandas as pd

    rng = np.random.default_rng(seed)
    truths = [random_plate_in_camera(rng) for _ in range(views)]
    noisy = [project_dots(t) + rng.normal(0, noise_px, (4, 2)) for t in truths]
    rows = []
    for name, flag in methods.items():
        errors = []
        for truth, px in zip(truths, noisy):
            ok, rvec, tvec = cv2.solvePnP(PLATE.dots_in_plate_m, px, CAMERA.matrix, CAMERA.dist_coeffs, flags=flag)
            errors.append(truth.distance_to(Transform.from_rvec_tvec(rvec, tvec, "plate", "camera")))
        t_mm, a_deg = np.array(errors).T * [[1000], [1]]
        rows.append(
            {
                "method": name,
                "median_mm": np.median(t_mm),
                "p95_mm": np.percentile(t_mm, 95),
                "median_deg": np.median(a_deg),
                "p95_deg": np.percentile(a_deg, 95),
            }
        )
    return pd.DataFrame(rows)
