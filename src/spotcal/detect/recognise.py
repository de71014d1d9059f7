"""Pattern recognition (thesis §3.1.3) and numbering (eq. 5-7), checked by geometry.

The thesis takes the 3 green regions nearest the median green size and the red region nearest
their mean size. Here that pick is only the first candidate. The others are the (red, 3 greens)
sets whose plain centroids nearly form a parallelogram with the red opposite one green, as any
view of a square nearly does, most parallelogram-like first. The first candidate whose numbered
dots pass every check of `CHECKS` (a square of side a through this camera, alike sizes, no glare)
is the plate, so a stray object of dot size or a red robot part no longer wins by size.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.camera import Camera, undistort_px
from ..session.model import Plate
from .geometry import SquareFit, fit_square
from .segment import Regions

MAX_CANDIDATES = 40  # bounds the work on a cluttered frame (each costs one IPPE solve)
PARALLELOGRAM_TOLERANCE = 0.2  # of the diagonal: a real plate at 40 cm is off by 8 % at 30° tilt, 12 % at 45°
MAX_RESIDUAL_PX = 0.25  # worst reprojection residual; a true plate in the simulator stays below 0.02 px
MAX_TILT_DEG = 70.0  # beyond this a parallelogram fits a square too easily to mean anything
SIZE_TOLERANCE = 1.25  # each dot's depth-corrected size within x/÷ this of the four's median
# (simulated clean frames stay within 0.92..1.06; glare or an occluder eating 15 % of a dot moves
# its centre by ~1 px)


@dataclass(frozen=True)
class Candidate:
    """Four regions tried as the plate: indices into the green and red regions, numbered dots 1..4."""

    greens: tuple[int, int, int]  # as dots 2, 3, 4
    red: int
    dots_px: np.ndarray  # 4x2, distorted pixels, numbered (dot 1 = red)
    fit: SquareFit
    reason: str  # "" when accepted, else a status with an explanation
    passed: int  # checks passed (`CHECKS`)

    @property
    def status(self) -> str:
        return self.reason.split(":")[0] if self.reason else "ok"


def thesis_pick(green_sizes: np.ndarray, red_sizes: np.ndarray) -> tuple[tuple[int, int, int], int]:
    """§3.1.3: the 3 greens nearest the median green size, the red nearest their mean size."""
    triple = np.argsort(np.abs(green_sizes - np.median(green_sizes)), kind="stable")[:3]
    red = int(np.argmin(np.abs(red_sizes - green_sizes[triple].mean())))
    return tuple(sorted(int(g) for g in triple)), red


def parallelograms(green_uv: np.ndarray, red_uv: np.ndarray) -> list[tuple[tuple[int, int, int], int]]:
    """(green triple, red) sets that nearly form a parallelogram, best first.

    For a red r and two greens a, b as its neighbours the fourth corner is a + b - r; the green
    nearest it is dot 3 when it lies within `PARALLELOGRAM_TOLERANCE` of the diagonal's length.
    """
    if len(green_uv) < 3:
        return []
    a, b = np.triu_indices(len(green_uv), 1)
    rows = np.arange(len(a))
    best: dict[tuple[tuple[int, int, int], int], float] = {}
    for r, red in enumerate(red_uv):
        gap = np.linalg.norm((green_uv[a] + green_uv[b] - red)[:, None, :] - green_uv[None, :, :], axis=2)
        gap[rows, a] = gap[rows, b] = np.inf
        c = gap.argmin(axis=1)
        error = gap[rows, c] / np.maximum(np.linalg.norm(green_uv[c] - red, axis=1), 1e-9)
        for k in np.flatnonzero(error < PARALLELOGRAM_TOLERANCE):
            key = (tuple(sorted((int(a[k]), int(b[k]), int(c[k])))), r)
            best[key] = min(best.get(key, np.inf), float(error[k]))
    return sorted(best, key=lambda key: (best[key], key))


def candidate_order(greens: Regions, reds: Regions):
    """The thesis's pick, then the parallelograms, at most `MAX_CANDIDATES` in all."""
    first = thesis_pick(greens.sizes.astype(float), reds.sizes.astype(float))
    rest = [c for c in parallelograms(greens.centroids, reds.centroids) if c != first]
    return [first, *rest][:MAX_CANDIDATES]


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


def _size_ratios(sizes: np.ndarray, fit: SquareFit, dots_in_plate_m: np.ndarray) -> np.ndarray:
    """Each dot's size over the median of the four, after scaling by squared depth (size ∝ 1/z²)."""
    depth = (fit.plate_in_camera[:3, :3] @ dots_in_plate_m.T)[2] + fit.plate_in_camera[2, 3]
    scaled = sizes * depth**2
    return scaled / np.median(scaled)


def _residual_check(fit: SquareFit, sizes, clipped, plate: Plate) -> str:
    if fit.residual_px > MAX_RESIDUAL_PX:
        return f"not_a_square: residual {fit.residual_px:.2f} px > {MAX_RESIDUAL_PX} px"
    return ""


def _tilt_check(fit: SquareFit, sizes, clipped, plate: Plate) -> str:
    tilt = _tilt_deg(fit)
    return f"not_a_square: tilted {tilt:.0f} deg > {MAX_TILT_DEG:.0f} deg" if tilt > MAX_TILT_DEG else ""


def _size_check(fit: SquareFit, sizes, clipped, plate: Plate) -> str:
    ratios = _size_ratios(np.asarray(sizes, float), fit, plate.dots_in_plate_m)
    worst = int(np.argmax(np.abs(np.log(ratios))))
    if 1 / SIZE_TOLERANCE <= ratios[worst] <= SIZE_TOLERANCE:
        return ""
    return (
        f"not_a_square: dot {worst + 1} is x{ratios[worst]:.2f} the others' size "
        f"(limit x/÷{SIZE_TOLERANCE}): glare, an occluder or another object"
    )


def _glare_check(fit: SquareFit, sizes, clipped, plate: Plate) -> str:
    """Saturated pixels touching a dot: specular glare has replaced part of it."""
    worst = int(np.argmax(clipped))
    return f"glare: {clipped[worst]} saturated pixel(s) touch dot {worst + 1}" if clipped[worst] > 0 else ""


CHECKS = (_residual_check, _tilt_check, _size_check, _glare_check)


def judge(dots_px, sizes, clipped, camera: Camera, plate: Plate) -> tuple[SquareFit, str, int]:
    """Fit the numbered dots (distorted px); the first failed check's reason ('' if none) and how many passed."""
    fit = fit_square(undistort_px(camera, dots_px), camera, plate)
    for passed, check in enumerate(CHECKS):
        reason = check(fit, sizes, clipped, plate)
        if reason:
            return fit, reason, passed
    return fit, "", len(CHECKS)


def closest(candidates: list[Candidate]) -> Candidate:
    """The candidate that came nearest to being the plate: most checks passed, then smallest residual."""
    return max(candidates, key=lambda c: (c.passed, -c.fit.residual_px))


def recognise(greens: Regions, green_px, reds: Regions, red_px, camera: Camera, plate: Plate) -> list[Candidate]:
    """Candidates tried, in order; the last one is the accepted plate when its reason is ''.

    ``green_px`` / ``red_px``: sub-pixel centres of each colour's regions (`frame.LazyCentres`).
    """
    tried = []
    green_sizes, red_sizes = greens.sizes.astype(float), reds.sizes.astype(float)
    for triple, red in candidate_order(greens, reds):
        order = number_dots(red_px[red], green_px[list(triple)])
        greens = tuple(triple[i] for i in order)
        dots = np.vstack([red_px[red], green_px[list(greens)]])
        sizes = np.concatenate([[red_sizes[red]], green_sizes[list(greens)]])
        clipped = [red_px.clipped(red), *(green_px.clipped(g) for g in greens)]
        tried.append(Candidate(greens, red, dots, *judge(dots, sizes, clipped, camera, plate)))
        if not tried[-1].reason:
            break
    return tried
