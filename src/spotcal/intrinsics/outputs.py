"""camera.json (docs/outputs.md): the camera the calibration uses, where it came from and its fit."""

from __future__ import annotations

import numpy as np

from ..core.camera import Camera
from ..core.errors import SessionError
from ..core.io import read_json
from ..core.lens_fit import Fit, Views

SOURCES = ("estimated", "session.yaml")


def camera_document(fit: Fit, source: str, views: Views, distortion) -> dict:
    """``source`` "estimated" (``fit.sigma`` holds the 1σ) or "session.yaml" (used as given)."""
    camera = fit.camera
    return {
        "width": camera.width,
        "height": camera.height,
        "fx": camera.fx,
        "fy": camera.fy,
        "cx": camera.cx,
        "cy": camera.cy,
        "dist": list(camera.dist),
        "source": source,
        "distortion_estimated": list(distortion) if source == "estimated" else [],
        "rms_px": fit.rms_px if np.isfinite(fit.rms_px) else None,  # none measured: a one-point target's
        "sigma": fit.sigma,
        "views": len(views),
        "per_view": [
            {"frame": int(f), "pose": int(p), "points": len(px), "rms_px": float(r)}
            for f, p, px, r in zip(views.frames, views.poses, views.pixels_px, fit.per_view_rms_px)
        ],
    }


def read_camera_json(path) -> Camera:
    """The camera of a camera.json, for the stages after intrinsics."""
    doc = read_json(path, "written by the intrinsics stage")
    try:
        return Camera(*(doc[k] for k in ("width", "height", "fx", "fy", "cx", "cy")), dist=tuple(doc["dist"]))
    except (KeyError, TypeError) as exc:
        raise SessionError(path, f"not a camera.json ({exc})") from None
