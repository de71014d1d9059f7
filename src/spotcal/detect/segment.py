"""4-neighbour segmentation with region sizes and the size filter (thesis §3.1.2)."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class Regions:
    """Connected regions of one mask that passed the size filter.

    ``labels`` is the label image (0 = background) of the mask's bounding box, whose top-left
    pixel is ``origin`` (u, v) in the image; ``ids`` are the labels kept, with their ``sizes``
    (pixels), bounding ``boxes`` (x, y, w, h) and plain ``centroids`` (u, v), in image pixels.
    """

    labels: np.ndarray
    origin: tuple[int, int]
    ids: np.ndarray
    sizes: np.ndarray
    boxes: np.ndarray
    centroids: np.ndarray

    def __len__(self) -> int:
        return len(self.ids)


def find_regions(mask: np.ndarray, min_size: int, max_size: int) -> Regions:
    # labelling only the box around the mask's pixels: most of a frame is empty
    x, y, w, h = cv2.boundingRect(mask)
    if w == 0:
        empty = np.zeros((0, 4), np.int32)
        return Regions(
            np.zeros((0, 0), np.int32), (0, 0), np.zeros(0, int), np.zeros(0, np.int32), empty, np.zeros((0, 2))
        )
    roi = np.ascontiguousarray(mask[y : y + h, x : x + w])
    count, labels, stats, centroids = cv2.connectedComponentsWithStats(roi, connectivity=4, ltype=cv2.CV_32S)
    sizes = stats[1:count, cv2.CC_STAT_AREA]
    keep = np.flatnonzero((sizes >= min_size) & (sizes <= max_size)) + 1
    boxes = stats[keep, :4] + np.array([x, y, 0, 0])
    return Regions(labels, (x, y), keep, stats[keep, cv2.CC_STAT_AREA], boxes, centroids[keep] + np.array([x, y]))
