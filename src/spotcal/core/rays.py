"""Camera rays through a few pixels (`rays_at`), and whether projected points lie inside the
image (`inside_image`): what the planner asks of the camera, and the simulator too."""

from __future__ import annotations

import numpy as np

from . import camera as lens
from .camera import Camera


def rays_at(camera: Camera, u_px: np.ndarray, v_px: np.ndarray) -> np.ndarray:
    """Ray directions (..., 3) with z = 1 through a few positions (N,): the bilinear interpolation of
    the rays of the four pixel centres around each position, computed by the lens model for those
    alone (`spotcal.sim.scene.rays` interpolates the same per-pixel rays, from the whole image's
    map, which costs a quarter of a second)."""
    u = np.clip(np.asarray(u_px, float).ravel(), 0, camera.width - 1)  # map_coordinates' mode="nearest"
    v = np.clip(np.asarray(v_px, float).ravel(), 0, camera.height - 1)
    u0, v0 = np.minimum(np.floor(u), camera.width - 2), np.minimum(np.floor(v), camera.height - 2)
    corners = np.stack([np.stack([u0 + du, v0 + dv], axis=-1) for dv in (0, 1) for du in (0, 1)])
    xy = lens.rays(camera, corners)[..., :2]
    fu, fv = (u - u0)[:, None], (v - v0)[:, None]
    xy = (1 - fv) * ((1 - fu) * xy[0] + fu * xy[1]) + fv * ((1 - fu) * xy[2] + fu * xy[3])
    return np.concatenate([xy, np.ones((len(u), 1))], axis=1).reshape(*np.shape(u_px), 3)


def inside_image(camera: Camera, px: np.ndarray, margin_px: float) -> bool:
    """Whether every point (N, 2) is finite and at least ``margin_px`` inside the image."""
    u, v = px[:, 0], px[:, 1]
    return bool(
        np.all(np.isfinite(px))
        and np.all((u >= margin_px) & (u <= camera.width - 1 - margin_px))
        and np.all((v >= margin_px) & (v <= camera.height - 1 - margin_px))
    )
