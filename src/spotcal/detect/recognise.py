"""Pattern recognition (thesis §3.1.3) and numbering (eq. 5-7), checked by geometry.

The thesis takes the 3 green regions nearest the median green size and the red region nearest
their mean size. Here that pick is only the first candidate: candidates are tried in the
thesis's size order, and the first whose numbered dots fit a square of side a through this
camera is accepted, so a stray object of dot size or a red robot part no longer wins by size.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations, islice, product

import numpy as np

from spotcal.session import Camera, Plate

from .geometry import SquareFit, fit_square, undistort_px

MAX_GREENS = 6  # candidate greens by size rank: C(6, 3) = 20 triples
MAX_REDS = 4
MAX_CANDIDATES = 40  # bounds the work on a cluttered frame (each costs one IPPE solve)
MAX_RESIDUAL_PX = 0.6  # worst reprojection residual of a true plate is < 0.2 px at thesis noise
MAX_TILT_DEG = 70.0  # beyond this a parallelogram fits a square too easily to mean anything
SIZE_SPREAD = 1.35  # largest / smallest depth-corrected green size: a dot cut by an occluder shrinks


@dataclass(frozen=True)
class Candidate:
    """Four regions tried as the plate: indices into the green and red regions, numbered dots 1..4."""

    greens: tuple[int, int, int]  # as dots 2, 3, 4
    red: int
    dots_px: np.ndarray  # 4x2, distorted pixels, numbered (dot 1 = red)
    fit: SquareFit | None
    reason: str  # "" when accepted, else a status with an explanation

    @property
    def status(self) -> str:
        return self.reason.split(":")[0] if self.reason else "ok"


def thesis_order(green_sizes: np.ndarray, red_sizes: np.ndarray):
    """Candidate (green triple, red) pairs, the thesis's choice first.

    Triples rank by total distance of their sizes from the median green size; reds by distance
    from the mean size of the triple (§3.1.3).
    """
    median = np.median(green_sizes)
    near_median = np.argsort(np.abs(green_sizes - median), kind="stable")[:MAX_GREENS]
    triples = sorted(combinations(sorted(near_median.tolist()), 3),
                     key=lambda t: (np.abs(green_sizes[list(t)] - median).sum(), t))
    for triple in triples:
        mean = green_sizes[list(triple)].mean()
        for red in np.argsort(np.abs(red_sizes - mean), kind="stable")[:MAX_REDS]:
            yield triple, int(red)


def number_dots(red_px: np.ndarray, greens_px: np.ndarray) -> np.ndarray:
    """Indices of the greens as dots 2, 3, 4 (eq. 5-7).

    Angles are taken about the mean of the four dots with v negated: image v points down, so
    counter-clockwise as seen from the camera (the plate frame, docs/session-format.md) is
    increasing atan2(-v, u). θ_i = θ̂_i − θ̂_1 (eq. 7), taken into [0, 2π), then sorted.
    """
    points = np.vstack([red_px, greens_px])
    offset = points - points.mean(axis=0)
    theta_hat = np.arctan2(-offset[:, 1], offset[:, 0])  # eq. 6
    theta = np.mod(theta_hat[1:] - theta_hat[0], 2 * np.pi)  # eq. 7
    return np.argsort(theta, kind="stable")


def _tilt_deg(fit: SquareFit) -> float:
    normal, position = fit.plate_in_camera[:3, 2], fit.plate_in_camera[:3, 3]
    cos = abs(normal @ position) / np.linalg.norm(position)
    return float(np.degrees(np.arccos(np.clip(cos, 0, 1))))


def _size_spread(sizes: np.ndarray, fit: SquareFit, dots_in_plate_m: np.ndarray) -> float:
    """Largest / smallest green size (dots 2-4) after scaling each by its squared depth (size ∝ 1/z²)."""
    depth = (fit.plate_in_camera[:3, :3] @ dots_in_plate_m.T)[2] + fit.plate_in_camera[2, 3]
    scaled = sizes[1:] * depth[1:] ** 2
    return float(scaled.max() / scaled.min())


def judge(dots_px, sizes, camera: Camera, plate: Plate) -> tuple[SquareFit, str]:
    """Fit the numbered dots (distorted px) and name what is wrong, '' if nothing."""
    fit = fit_square(undistort_px(dots_px, camera), camera, plate)
    if fit.residual_px > MAX_RESIDUAL_PX:
        return fit, f"not_a_square: residual {fit.residual_px:.2f} px > {MAX_RESIDUAL_PX} px"
    tilt = _tilt_deg(fit)
    if tilt > MAX_TILT_DEG:
        return fit, f"not_a_square: tilted {tilt:.0f} deg > {MAX_TILT_DEG:.0f} deg"
    spread = _size_spread(np.asarray(sizes, float), fit, plate.dots_in_plate_m)
    if spread > SIZE_SPREAD:
        return fit, f"not_a_square: green sizes differ by x{spread:.2f} > x{SIZE_SPREAD} (a dot cut off?)"
    return fit, ""


def recognise(green_px, green_sizes, red_px, red_sizes, camera: Camera, plate: Plate) -> list[Candidate]:
    """Candidates tried, in order; the last one is the accepted plate when its reason is ''."""
    tried = []
    for triple, red in islice(thesis_order(green_sizes, red_sizes), MAX_CANDIDATES):
        order = number_dots(red_px[red], green_px[list(triple)])
        greens = tuple(triple[i] for i in order)
        dots = np.vstack([red_px[red], green_px[list(greens)]])
        sizes = np.concatenate([[red_sizes[red]], green_sizes[list(greens)]])
        fit, reason = judge(dots, sizes, camera, plate)
        tried.append(Candidate(greens, red, dots, fit, reason))
        if not reason:
            break
    return tried
