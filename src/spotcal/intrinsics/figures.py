"""The intrinsics stage's figures: RMS per view and the residuals over the image."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.camera import project_px
from ..core.figures import Manifest
from ..core.lens_fit import Fit, Views
from .plots import plot_residuals, plot_view_rms

VIEWS_PLOT = "plots/intrinsics_views.png"
RESIDUALS_PLOT = "plots/intrinsics_residuals.png"


def residuals_px(fit: Fit, views: Views) -> tuple[np.ndarray, np.ndarray]:
    """(pixels, projected − detected) of every point of every view, each view at its own pose."""
    found = [
        project_px(fit.camera, pose.apply(o)) - p
        for pose, o, p in zip(fit.target_in_camera, views.object_points_m, views.pixels_px)
    ]
    return np.vstack(views.pixels_px), np.vstack(found)


def write_figures(fit: Fit, views: Views, source: str, manifest_path) -> Path:
    manifest = Manifest(Path(manifest_path).parent)
    if not len(fit.per_view_rms_px):  # a one-point target: no view measures the camera's fit
        return manifest.write(manifest_path)
    estimated = source == "estimated"
    what = "estimated from these views" if estimated else "as session.yaml states it"
    spread = ""
    if fit.sigma is not None:
        spread = " 1σ: " + ", ".join(f"{k} {fit.sigma[k]:.2f} px" for k in ("fx", "fy", "cx", "cy")) + "."
    manifest.add(
        plot_view_rms(views.frames, fit.per_view_rms_px, fit.rms_px, f"Reprojection error per view, camera {what}"),
        VIEWS_PLOT,
        "Intrinsics: the fit per view",
        f"RMS distance between the detected points and the camera model's projection of the board at "
        f"each view's own pose, {len(views)} views; the camera {what}. RMS over all points "
        f"{fit.rms_px:.3f} px.{spread} A view far above the others has a bad detection or a moved board.",
    )
    pixels, residuals = residuals_px(fit, views)
    manifest.add(
        plot_residuals(pixels, residuals, (fit.camera.width, fit.camera.height), "Residuals over the image"),
        RESIDUALS_PLOT,
        "Intrinsics: where the residuals are",
        "Each detected point's residual (projection − detection), magnified, at its place in the image. "
        "Arrows that grow towards the corners or turn around the centre mean the distortion model is "
        "too simple (session.yaml intrinsics: distortion).",
    )
    return manifest.write(manifest_path)
