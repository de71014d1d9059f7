"""Sub-pixel dot centres: a chroma-weighted centroid on a window around each region.

Chroma (max - min of B, G, R) of a pixel mixing a coloured dot with the grey plate grows
linearly with the dot's coverage of the pixel, so anti-aliased edge pixels that failed the
threshold still pull the centroid their share, while white glare (low chroma) barely counts.
"""

from __future__ import annotations

import cv2
import numpy as np

from .segment import Regions

SATURATED = 250  # a channel this bright is clipped: specular glare, whose light is not the dot's
PAD_PX = 3  # window margin: anti-aliased edge pixels lie within ~2 px of the thresholded region
_NEAR = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))


def _window(box, shape) -> tuple[int, int, int, int]:
    x, y, w, h = (int(b) for b in box)
    return max(x - PAD_PX, 0), max(y - PAD_PX, 0), min(x + w + PAD_PX, shape[1]), min(y + h + PAD_PX, shape[0])


def _own_mask(regions: Regions, k: int, x0: int, y0: int, x1: int, y1: int) -> np.ndarray:
    """Region k's pixels on the window; the window may reach past the labelled box."""
    ox, oy = regions.origin
    h, w = regions.labels.shape
    ax0, ay0, ax1, ay1 = max(x0, ox), max(y0, oy), min(x1, ox + w), min(y1, oy + h)
    own = np.zeros((y1 - y0, x1 - x0), np.uint8)
    own[ay0 - y0 : ay1 - y0, ax0 - x0 : ax1 - x0] = (
        regions.labels[ay0 - oy : ay1 - oy, ax0 - ox : ax1 - ox] == regions.ids[k]
    )
    return own


def region_centre_px(image_bgr: np.ndarray, regions: Regions, k: int) -> tuple[np.ndarray, int]:
    """(u, v) pixels of region ``k`` and how many clipped pixels touch it.

    The centre weights chroma above the local background over the region's 2-px neighbourhood.
    """
    x0, y0, x1, y1 = _window(regions.boxes[k], image_bgr.shape)
    own = _own_mask(regions, k, x0, y0, x1, y1)
    near = cv2.dilate(own, _NEAR)
    patch = image_bgr[y0:y1, x0:x1]
    brightest = patch.max(axis=2)
    chroma = brightest.astype(np.float32) - patch.min(axis=2)
    clipped = int(np.count_nonzero((brightest >= SATURATED) & (near > 0)))
    outside = chroma[near == 0]
    background = float(np.median(outside)) if outside.size else 0.0
    weight = np.clip(chroma - background, 0, None) * near
    m = cv2.moments(weight)
    if m["m00"] <= 0:
        return regions.centroids[k].astype(float), clipped
    return np.array([x0 + m["m10"] / m["m00"], y0 + m["m01"] / m["m00"]]), clipped
