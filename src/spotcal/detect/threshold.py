"""HSV thresholding (thesis §3.1.1) with boxes in degrees on OpenCV's 8-bit HSV."""

from __future__ import annotations

import math

import cv2
import numpy as np

from ..session.model import HSVBox

HUE_STEPS = 180  # cv2.COLOR_BGR2HSV stores hue as degrees / 2 in 0..179


def to_hsv(image_bgr: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(image_bgr, cv2.COLOR_BGR2HSV)


def _hue_bands(h_deg: tuple[float, float]) -> list[tuple[int, int]]:
    """Inclusive 8-bit hue bands for [min, max] degrees; min > max is the band through 0."""
    lo, hi = math.ceil(h_deg[0] / 2), min(math.floor(h_deg[1] / 2), HUE_STEPS - 1)
    if h_deg[0] <= h_deg[1]:
        return [(lo, hi)]
    return [(lo, HUE_STEPS - 1), (0, hi)]


def box_mask(hsv: np.ndarray, box: HSVBox) -> np.ndarray:
    """255 where H, S and V all lie in the box (inclusive), else 0."""
    mask = None
    for h_lo, h_hi in _hue_bands(box.h):
        lower = np.array([h_lo, box.s[0], box.v[0]], dtype=np.uint8)
        upper = np.array([h_hi, box.s[1], box.v[1]], dtype=np.uint8)
        band = cv2.inRange(hsv, lower, upper)
        mask = band if mask is None else cv2.bitwise_or(mask, band)
    return mask
