"""One frame -> the four numbered dots and the plate centre, or a named reason why not."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.camera import Camera, distort_px
from ..session.model import Detection, Plate
from .centres import region_centre_px
from .geometry import diagonal_intersection_px
from .recognise import Candidate, closest, recognise
from .segment import Regions, find_regions
from .threshold import box_mask, to_hsv


class LazyCentres:
    """Sub-pixel centres of one colour's regions, computed only for regions a candidate uses."""

    def __init__(self, image_bgr: np.ndarray, regions: Regions):
        self._image, self._regions, self._done = image_bgr, regions, {}

    def _get(self, k: int) -> tuple[np.ndarray, int]:
        if k not in self._done:
            self._done[k] = region_centre_px(self._image, self._regions, k)
        return self._done[k]

    def __getitem__(self, ks):
        if np.ndim(ks) == 0:
            return self._get(int(ks))[0]
        return np.array([self[k] for k in ks]).reshape(-1, 2)

    def clipped(self, k) -> int:
        """Saturated pixels touching region k (specular glare)."""
        return self._get(int(k))[1]


@dataclass
class Steps:
    """What each step produced, for testing mode (`spotcal.detect.testing`)."""

    green_mask: np.ndarray | None = None
    red_mask: np.ndarray | None = None
    greens: Regions | None = None
    reds: Regions | None = None
    candidates: list[Candidate] = field(default_factory=list)


@dataclass
class FrameResult:
    status: str  # "ok" or a reason (docs/outputs.md)
    reason: str = ""  # human explanation of a rejection
    dots_px: np.ndarray | None = None  # 4x2 distorted pixels, dot 1 red
    centre_px: np.ndarray | None = None  # intersection of the diagonals, distorted pixels
    centre_mean_px: np.ndarray | None = None  # thesis: mean of the four dots
    sizes: np.ndarray | None = None  # region sizes of dots 1..4, pixels
    regions: int | None = None  # regions left after the size filter
    steps: Steps = field(default_factory=Steps)


def detect_frame(image_bgr, detection: Detection, camera: Camera, plate: Plate) -> FrameResult:
    """Thesis §3.1 on one BGR frame (uint8, camera.height x camera.width)."""
    if image_bgr is None:
        return FrameResult("unreadable", "the image could not be decoded")
    if image_bgr.shape[:2] != (camera.height, camera.width):
        h, w = image_bgr.shape[:2]
        return FrameResult("wrong_size", f"{w}x{h} px, the camera is {camera.width}x{camera.height}")
    hsv = to_hsv(image_bgr)
    steps = Steps(box_mask(hsv, detection.green), box_mask(hsv, detection.red))
    steps.greens = find_regions(steps.green_mask, detection.min_size, detection.max_size)
    steps.reds = find_regions(steps.red_mask, detection.min_size, detection.max_size)
    result = FrameResult("ok", regions=len(steps.greens) + len(steps.reds), steps=steps)
    early = _count_problem(steps, detection)
    if early:
        result.status, result.reason = early
        return result
    steps.candidates = recognise(
        steps.greens,
        LazyCentres(image_bgr, steps.greens),
        steps.reds,
        LazyCentres(image_bgr, steps.reds),
        camera,
        plate,
    )
    return _finish(result, steps, camera)


def _count_problem(steps: Steps, detection: Detection) -> tuple[str, str] | None:
    total = len(steps.greens) + len(steps.reds)
    if total > detection.max_count:
        return "too_many_regions", f"{total} regions after the size filter > max_count {detection.max_count}"
    if len(steps.greens) < 3:
        return (
            "missing_green",
            f"{len(steps.greens)} green regions of {detection.min_size}..{detection.max_size} px, need 3",
        )
    if len(steps.reds) < 1:
        return "missing_red", f"no red region of {detection.min_size}..{detection.max_size} px"
    return None


def _finish(result: FrameResult, steps: Steps, camera: Camera) -> FrameResult:
    best = closest(steps.candidates)
    if best.reason:
        result.status = best.status
        result.reason = f"{len(steps.candidates)} candidate(s) rejected; the nearest to a plate: {best.reason}"
        return result
    dots = best.dots_px
    result.dots_px = dots
    result.centre_px = distort_px(camera, diagonal_intersection_px(best.fit.dots_undistorted_px))
    result.centre_mean_px = dots.mean(axis=0)
    result.sizes = np.concatenate([steps.reds.sizes[[best.red]], steps.greens.sizes[list(best.greens)]])
    return result
