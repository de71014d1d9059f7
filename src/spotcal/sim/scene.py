"""How the simulator's pixels see the lab: rays through every pixel and its sub-samples, where they
meet a plane, and the coverage of each pixel. The lab itself (the camera rig of thesis Table 2,
the table) is `spotcal.core.lab`, the plate as made `spotcal.core.plate`, rays through a few
pixels `spotcal.core.rays`.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.ndimage import map_coordinates

from ..core import camera as lens
from ..core.camera import Camera
from ..core.transforms import Transform
from ..session.model import Plate


@lru_cache(maxsize=4)
def _ray_map(camera: Camera) -> np.ndarray:
    """Normalised undistorted (x, y) of every pixel centre, shape (2, height, width).

    The lens model's own iteration (`spotcal.core.camera`), so that inverse rendering and
    cv2.projectPoints agree far below 0.01 px.
    """
    v, u = np.mgrid[0 : camera.height, 0 : camera.width].astype(np.float64)
    xy = lens.rays(camera, np.stack([u.ravel(), v.ravel()], axis=1))[:, :2]
    return xy.reshape(camera.height, camera.width, 2).transpose(2, 0, 1).copy()


def rays(camera: Camera, u_px: np.ndarray, v_px: np.ndarray) -> np.ndarray:
    """Ray directions (..., 3) with z = 1 through the given (sub)pixel positions.

    Bilinear interpolation of the per-pixel map: the distortion is smooth, so the error is a few
    1e-5 of a pixel at most (3.6e-5 px measured against the exact undistortion), while cv2.remap
    would quantise positions to 1/32 px.
    """
    grid = _ray_map(camera)
    coords = np.stack([np.asarray(v_px, float).ravel(), np.asarray(u_px, float).ravel()])
    x = map_coordinates(grid[0], coords, order=1, mode="nearest")
    y = map_coordinates(grid[1], coords, order=1, mode="nearest")
    return np.stack([x, y, np.ones_like(x)], axis=-1).reshape(*np.shape(u_px), 3)


def pixel_rays(camera: Camera) -> np.ndarray:
    """`rays` at every pixel centre (H, W, 3), bit for bit: at whole pixels map_coordinates gives the
    map itself plus zero-weight terms, which add 0.0 (a -0.0 becomes 0.0) where the map is finite."""
    grid = _ray_map(camera)
    if not np.isfinite(grid).all():
        return rays(camera, *np.meshgrid(np.arange(camera.width), np.arange(camera.height)))
    out = np.empty((camera.height, camera.width, 3))
    out[..., 0], out[..., 1], out[..., 2] = grid[0] + 0.0, grid[1] + 0.0, 1.0
    return out


def subpixel_rays(camera: Camera, rows: np.ndarray, cols: np.ndarray, factor: int) -> np.ndarray:
    """`rays` at the factor x factor sub-samples of pixels (rows, cols) (N,): (N, factor², 3), the
    samples of a pixel in `subpixel_offsets` order, bit for bit what `rays` gives at those positions.

    `rays` is scipy's order-1 map_coordinates, whose sum t = 0 + g00·wv0·wu0 + g01·wv0·wu1 +
    g10·wv1·wu0 + g11·wv1·wu1 (left to right, the v weight first) is done here on whole blocks.
    When ``factor`` is a power of two (2, 4, 8 ...) a sub-sample's offset from its pixel centre is
    exact in binary and never 0, so the samples in a quarter of a pixel share its four neighbours,
    and a row or column of them their weights: each neighbour is looked up once per pixel and
    quarter, not once per sample. Other factors and the pixels on the image's border (all of an
    image under three pixels a side) go through `rays`.
    """
    rows, cols = np.asarray(rows, int), np.asarray(cols, int)
    out = np.empty((len(rows), factor, factor, 3))
    out[..., 2] = 1.0
    slow = np.ones(len(rows), bool)
    if factor >= 2 and factor & (factor - 1) == 0 and min(camera.width, camera.height) >= 3:
        _interior_subpixel_rays(_ray_map(camera), rows, cols, factor, out)
        slow = (rows < 1) | (rows > camera.height - 2) | (cols < 1) | (cols > camera.width - 2)
    if slow.any():
        du, dv = subpixel_offsets(factor)
        out[slow] = rays(camera, cols[slow, None] + du, rows[slow, None] + dv).reshape(-1, factor, factor, 3)
    return out.reshape(len(rows), factor * factor, 3)


def _interior_subpixel_rays(grid: np.ndarray, rows, cols, factor: int, out: np.ndarray) -> None:
    """`subpixel_rays` x and y into out (N, factor, factor, 3), right for pixels off the border.

    The products run along the pixels (N innermost), where numpy's loops are long, and are turned
    into the callers' layout once at the end.
    """
    rows = np.clip(rows, 1, grid.shape[1] - 2)
    cols = np.clip(cols, 1, grid.shape[2] - 2)
    offsets, half = _offsets(factor), factor // 2
    quarters = ((-1, slice(0, half)), (0, slice(half, factor)))  # (neighbour row or column, samples)
    sample_major = np.empty((factor, factor, len(rows)))
    for axis in (0, 1):
        near = {(dr, dc): grid[axis][rows + dr, cols + dc] for dr in (-1, 0, 1) for dc in (-1, 0, 1)}
        for shift_v, part_v in quarters:
            wv0 = (1.0 - (offsets[part_v] - shift_v))[:, None, None]
            wv1 = 1.0 - wv0  # scipy's last weight: one minus the others
            for shift_u, part_u in quarters:
                wu0 = (1.0 - (offsets[part_u] - shift_u))[:, None]
                wu1 = 1.0 - wu0
                t = (near[shift_v, shift_u] * wv0) * wu0
                t += 0.0  # scipy's sum starts at 0: a first term of -0.0 becomes 0.0
                t += (near[shift_v, shift_u + 1] * wv0) * wu1
                t += (near[shift_v + 1, shift_u] * wv1) * wu0
                t += (near[shift_v + 1, shift_u + 1] * wv1) * wu1
                sample_major[part_v, part_u] = t
        out[..., axis] = sample_major.transpose(2, 0, 1)


def _offsets(factor: int) -> np.ndarray:
    """Sub-sample offsets (factor,) from the pixel centre along one axis, pixels."""
    return (np.arange(factor) + 0.5) / factor - 0.5


def subpixel_offsets(factor: int) -> tuple[np.ndarray, np.ndarray]:
    """(du, dv) (factor²,) of a pixel's sub-samples from its centre, pixels, u fastest."""
    du, dv = np.meshgrid(_offsets(factor), _offsets(factor))
    return du.ravel(), dv.ravel()


def intersect_plane(directions: np.ndarray, plane_in_camera: Transform) -> np.ndarray:
    """Where rays from the camera centre meet the z = 0 plane of a frame, in that frame's (x, y), metres.

    Rays parallel to or pointing away from the plane give NaN.
    """
    rotation, origin = plane_in_camera.rotation, plane_in_camera.translation_m
    normal = rotation[:, 2]
    denom = directions @ normal
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(np.abs(denom) > 1e-12, (origin @ normal) / denom, np.nan)
    scale = np.where(scale > 0, scale, np.nan)
    hits = np.empty_like(directions)
    for k in range(3):  # a coordinate at a time: numpy's loops over a last axis of three are slow
        np.subtract(directions[..., k] * scale, origin[k], out=hits[..., k])
    return (hits @ rotation)[..., :2]


def squared_distance(xy: np.ndarray, point) -> np.ndarray:
    """|xy - point|² of plane points (..., 2): the sum np.sum(..., axis=-1) gives, bit for bit, without
    its reduction over an axis of two, which costs more than the arithmetic on millions of samples."""
    return (xy[..., 0] - point[0]) ** 2 + (xy[..., 1] - point[1]) ** 2


def supersample_rays(camera: Camera, box: tuple[int, int, int, int], factor: int) -> np.ndarray:
    """`rays` at the factor x factor sub-samples of every pixel of box (u0, v0, u1, v1), exclusive
    ends: (h·factor, w·factor, 3), sub-sample (i·factor + a, j·factor + b) in pixel (v0 + i, u0 + j).

    Pixel j spans [j - 0.5, j + 0.5] (OpenCV's centre-of-pixel origin).
    """
    u0, v0, u1, v1 = box
    h, w = max(v1 - v0, 0), max(u1 - u0, 0)  # a box off the image is empty
    rows, cols = np.divmod(np.arange(h * w), max(w, 1))
    per_pixel = subpixel_rays(camera, rows + v0, cols + u0, factor).reshape(h, w, factor, factor, 3)
    return per_pixel.transpose(0, 2, 1, 3, 4).reshape(h * factor, w * factor, 3)


def block_mean(samples: np.ndarray, factor: int) -> np.ndarray:
    """Average factor x factor blocks: the coverage of each pixel."""
    h, w = samples.shape[0] // factor, samples.shape[1] // factor
    return samples.reshape(h, factor, w, factor).mean(axis=(1, 3))


def dots_in_camera_m(plate: Plate, plate_in_camera: Transform) -> np.ndarray:
    return plate_in_camera.apply(plate.dots_in_plate_m)


def facing_angle_deg(plate_in_camera: Transform) -> float:
    """Angle between the plate z axis and the direction from the plate to the camera."""
    to_camera = -plate_in_camera.translation_m
    to_camera /= np.linalg.norm(to_camera)
    return math.degrees(math.acos(np.clip(plate_in_camera.rotation[:, 2] @ to_camera, -1, 1)))
