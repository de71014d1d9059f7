"""FraDIA's testing mode (thesis §4.3): every step of the detection of one frame, as images.

`explain_frame` runs the same `detect_frame` the pipeline runs and draws what each step saw;
`spotcal.detect.plots.plot_explanation` lays the images out as one figure.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from ..core.camera import Camera
from ..session.model import Detection, Plate
from .frame import FrameResult, Steps, detect_frame
from .recognise import closest
from .segment import Regions

KEPT = {"green": (60, 220, 60), "red": (230, 50, 50)}  # RGB of kept regions in the label image
DROPPED = (110, 110, 110)  # regions outside [min_size, max_size]
ZOOM_MARGIN_PX = 40
NOTED_CANDIDATES = 8  # the thesis's pick and the next few say enough


@dataclass
class Explanation:
    result: FrameResult
    images: dict[str, np.ndarray] = field(default_factory=dict)  # title -> RGB uint8
    notes: list[str] = field(default_factory=list)  # one line per step
    zoom: tuple[int, int, int, int] | None = None  # x0, y0, x1, y1 of the plate, for close-ups


def explain_frame(image_bgr, detection: Detection, camera: Camera, plate: Plate) -> Explanation:
    result = detect_frame(image_bgr, detection, camera, plate)
    out = Explanation(result)
    if image_bgr is None:
        out.notes.append(f"{result.status}: {result.reason}")
        return out
    rgb = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2RGB)
    out.images["frame"] = rgb
    steps = result.steps
    if steps.green_mask is None:
        out.notes.append(f"{result.status}: {result.reason}")
        return out
    out.images["threshold: green box"] = steps.green_mask
    out.images["threshold: red box"] = steps.red_mask
    out.images["regions (grey: outside the size range)"] = _regions_image(steps, rgb.shape)
    out.notes += _threshold_notes(steps, detection)
    out.images["candidates tried"] = _candidates_image(rgb, steps)
    out.notes += _candidate_notes(steps)
    out.images["numbered dots"] = _numbered_image(rgb, result)
    out.notes.append(f"result: {result.status}" + (f" ({result.reason})" if result.reason else ""))
    out.zoom = _zoom(steps, rgb.shape)
    return out


def _threshold_notes(steps: Steps, detection: Detection) -> list[str]:
    g, r = detection.green, detection.red
    return [
        f"green box h {g.h[0]:g}..{g.h[1]:g} deg, s {g.s[0]:g}..{g.s[1]:g}, v {g.v[0]:g}..{g.v[1]:g}: "
        f"{int(np.count_nonzero(steps.green_mask))} px; red box h {r.h[0]:g}..{r.h[1]:g} deg"
        + (" (through 0)" if r.h[0] > r.h[1] else "")
        + f": {int(np.count_nonzero(steps.red_mask))} px",
        f"regions of {detection.min_size}..{detection.max_size} px: green sizes {steps.greens.sizes.tolist()}, "
        f"red sizes {steps.reds.sizes.tolist()} (max_count {detection.max_count})",
    ]


def _candidate_notes(steps: Steps) -> list[str]:
    notes = [f"candidate {k + 1}: {c.reason or 'accepted'}" for k, c in enumerate(steps.candidates)]
    if len(notes) <= NOTED_CANDIDATES:
        return notes
    return [*notes[: NOTED_CANDIDATES - 1], f"... {len(notes) - NOTED_CANDIDATES} more ...", notes[-1]]


def _paint(canvas: np.ndarray, regions: Regions, colour) -> None:
    x, y = regions.origin
    h, w = regions.labels.shape
    window = canvas[y : y + h, x : x + w]
    window[regions.labels > 0] = DROPPED
    window[np.isin(regions.labels, regions.ids)] = colour


def _regions_image(steps: Steps, shape) -> np.ndarray:
    canvas = np.zeros(shape, np.uint8)
    _paint(canvas, steps.greens, KEPT["green"])
    _paint(canvas, steps.reds, KEPT["red"])
    return canvas


def _candidates_image(rgb: np.ndarray, steps: Steps) -> np.ndarray:
    canvas = rgb.copy()
    for k, cand in enumerate(steps.candidates):
        colour = (0, 255, 0) if not cand.reason else (255, 160, 0)
        pts = np.round(cand.dots_px[[0, 1, 2, 3, 0]]).astype(np.int32)
        cv2.polylines(canvas, [pts], False, colour, 1, cv2.LINE_AA)
        u, v = pts[0]
        cv2.putText(
            canvas, str(k + 1), (int(u) + 6, int(v) - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv2.LINE_AA
        )
    return canvas


def _numbered_image(rgb: np.ndarray, result: FrameResult) -> np.ndarray:
    canvas = rgb.copy()
    if result.dots_px is None:
        return canvas
    for i, (u, v) in enumerate(result.dots_px):
        cv2.drawMarker(canvas, (round(u), round(v)), (255, 255, 255), cv2.MARKER_CROSS, 9, 1)
        cv2.putText(
            canvas,
            str(i + 1),
            (round(u) + 7, round(v) - 7),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.5,
            (255, 255, 0),
            1,
            cv2.LINE_AA,
        )
    cv2.drawMarker(
        canvas, tuple(int(c) for c in np.round(result.centre_px)), (0, 255, 255), cv2.MARKER_TILTED_CROSS, 9, 1
    )
    return canvas


def _zoom(steps: Steps, shape) -> tuple[int, int, int, int] | None:
    if not steps.candidates:
        return None
    pts = closest(steps.candidates).dots_px
    x0, y0 = np.maximum(pts.min(axis=0) - ZOOM_MARGIN_PX, 0).astype(int)
    x1, y1 = np.minimum(pts.max(axis=0) + ZOOM_MARGIN_PX, [shape[1], shape[0]]).astype(int)
    return int(x0), int(y0), int(x1), int(y1)
