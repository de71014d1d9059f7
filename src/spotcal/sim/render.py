"""Images of the simulated lab: background, arm, plate and dots, then the sensor.

Colours are given in the thesis's HSV units (hue in degrees, S and V 0..255) so that they can be
read against the detection boxes of thesis Table 3 (spotcal.session.Detection).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..core.camera import Camera, project_px
from ..core.lab import TABLE_Z_M
from ..core.plate import DOT_RADIUS_M, GREEN_DOT, PLATE, PLATE_HALF_DIAGONAL_M, RED_DOT, bgr, plate_outline_in_plate_m
from ..core.transforms import Transform
from ..session.model import Plate
from . import scene

# (hue deg, S, V): outside both Table 3 boxes, but for the robot (the plate's: `spotcal.core.plate`).
ROBOT = (6.0, 165.0, 128.0)  # IRp-6 paint: passes the red box, but in regions far above max_size
TABLE = (35.0, 28.0, 118.0)
BELT = (0.0, 8.0, 42.0)
BELT_SLAT = (0.0, 8.0, 70.0)
RAIL = (210.0, 12.0, 160.0)
OCCLUDER = (30.0, 20.0, 150.0)
BELT_X_M = (0.92, 1.16)
SLAT_PITCH_M = 0.06
LIGHT_REFERENCE_M = 1.10
GLARE_SIGMA_M, GLARE_PEAK = 0.006, 170.0  # a lamp's reflection on the glossy plate (thesis §5.4)
# Arm links as tubes (from point, to point, radius m) over the points of arm.arm_points_in_base:
# joint origins 0..5 (shoulder at 1), the effector (6) and the gripper tip (7).
ARM_TUBES = ((1, 2, 0.06), (2, 3, 0.05), (3, 4, 0.045), (4, 6, 0.04), (6, 7, 0.022))


def lit(hsv_deg, distance_m: float, lighting: bool) -> np.ndarray:
    """A plate colour as seen at ``distance_m`` from the lamp beside the camera (thesis §5.4).

    Nearer is brighter and more saturated, and the hue drifts a few degrees; the exponents keep
    the thesis's default boxes valid from 0.4 m to 1.2 m, as its experiments were.
    """
    if not lighting:
        return bgr(hsv_deg)
    h, s, v = hsv_deg
    gain = (LIGHT_REFERENCE_M / distance_m) ** 0.25
    return bgr((h + 5.0 * (distance_m - LIGHT_REFERENCE_M), min(255.0, s * gain**0.5), min(255.0, v * gain)))


def lamp_falloff(camera: Camera) -> np.ndarray:
    """cos^2 of the angle off the optical axis, per pixel (H x W x 1)."""
    d = scene.pixel_rays(camera)
    return (1.0 / np.sum(d * d, axis=-1))[..., None].astype(np.float32)


def _smooth_field(rng: np.random.Generator, x: np.ndarray, y: np.ndarray, amplitude: float) -> np.ndarray:
    """Low-frequency brightness variation (stains, uneven paint) as a sum of random waves, metres."""
    field = np.zeros_like(x)
    for _ in range(6):
        k = rng.uniform(4, 25, 2) * rng.choice([-1, 1], 2)
        field += np.sin(k[0] * x + k[1] * y + rng.uniform(0, 2 * np.pi))
    return amplitude * field / 6


def background(camera: Camera, camera_in_base: Transform, rng: np.random.Generator) -> np.ndarray:
    """Table, conveyor belt and rails seen through the lens, float BGR (H x W x 3)."""
    table_in_camera = camera_in_base.inverse() @ Transform.from_rotation_translation(
        np.eye(3), [0, 0, TABLE_Z_M], "table", "base"
    )
    xy = scene.intersect_plane(scene.pixel_rays(camera), table_in_camera)
    x, y = xy[..., 0], xy[..., 1]
    image = np.empty((camera.height, camera.width, 3), np.float32)
    image[:] = bgr(TABLE)
    on_belt = (x > BELT_X_M[0]) & (x < BELT_X_M[1])
    image[on_belt] = bgr(BELT)
    slat = on_belt & (np.mod(y, SLAT_PITCH_M) < 0.006)
    image[slat] = bgr(BELT_SLAT)
    rails = (np.abs(x - BELT_X_M[0]) < 0.012) | (np.abs(x - BELT_X_M[1]) < 0.012)
    image[rails] = bgr(RAIL)
    image *= (1.0 + _smooth_field(rng, x, y, 0.12))[..., None]
    return image


def add_stray_objects(image, camera: Camera, camera_in_base: Transform, rng, count: int) -> None:
    """Dot-sized green and red things lying on the table (screws, caps): they pass the colour boxes."""
    depth_m = camera_in_base.translation_m[2] - TABLE_Z_M
    for i in range(count):
        u, v = rng.uniform(20, camera.width - 20), rng.uniform(20, camera.height - 20)
        radius_px = rng.uniform(0.005, 0.011) * camera.fx / depth_m
        _disc(image, (u, v), radius_px, bgr(GREEN_DOT if i % 2 == 0 else RED_DOT))


def _disc(image, centre_px, radius_px: float, colour) -> None:
    shift = 4  # sub-pixel centre and radius, 1/16 px
    centre = tuple(int(round(c * 2**shift)) for c in centre_px)
    cv2.circle(image, centre, int(round(radius_px * 2**shift)), tuple(float(c) for c in colour), -1, cv2.LINE_AA, shift)


@dataclass
class PoseView:
    """What is in front of the camera at one pose."""

    plate_in_camera: Transform
    arm_points_in_camera_m: np.ndarray | None  # see ARM_TUBES
    painted: tuple[bool, bool, bool, bool]  # dots present on the plate
    glare_in_plate_m: np.ndarray | None  # centre of a specular highlight


def draw_arm(image, camera: Camera, points_in_camera_m: np.ndarray) -> None:
    """The arm links as tubes, far ones first, clipped to the field of view (distortion diverges outside)."""
    tubes = [(points_in_camera_m[a], points_in_camera_m[b], r) for a, b, r in ARM_TUBES]
    tubes.sort(key=lambda t: -(t[0][2] + t[1][2]))
    shade = bgr(ROBOT)
    for i, (start, end, radius) in enumerate(tubes):
        samples = start + np.linspace(0, 1, 40)[:, None] * (end - start)
        normalised = samples[:, :2] / samples[:, 2:3]
        keep = (samples[:, 2] > 0.05) & np.all(np.abs(normalised) < 0.6, axis=1)
        if keep.sum() < 2:
            continue
        px = project_px(camera, samples[keep])
        width = 2 * radius * camera.fx / samples[keep, 2].mean()
        colour = tuple(float(c) for c in shade * (0.9 + 0.05 * i))
        cv2.polylines(image, [np.round(px * 16).astype(np.int32)], False, colour, max(1, int(width)), cv2.LINE_AA, 4)


def _plate_box(camera: Camera, plate_in_camera: Transform) -> tuple[int, int, int, int]:
    outline = project_px(camera, plate_in_camera.apply(plate_outline_in_plate_m()))
    lo = np.floor(outline.min(axis=0)).astype(int) - 2
    hi = np.ceil(outline.max(axis=0)).astype(int) + 3
    lo = np.maximum(lo, 0)
    hi = np.minimum(hi, [camera.width, camera.height])
    return int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1])


def draw_plate(image, camera: Camera, plate: Plate, view: PoseView, factor: int, lighting: bool) -> None:
    """The plate and its dots by exact inverse rendering: every sub-sample's ray meets the plate plane.

    Coverage per pixel is the mean over factor x factor sub-samples, so edges are anti-aliased and
    the centroid of a dot matches the projection of its centre to a few thousandths of a pixel.
    """
    box = _plate_box(camera, view.plate_in_camera)
    u0, v0, u1, v1 = box
    xy = scene.intersect_plane(scene.supersample_rays(camera, box, factor), view.plate_in_camera)
    on_plate = np.abs(xy[..., 0]) + np.abs(xy[..., 1]) <= PLATE_HALF_DIAGONAL_M
    distance = float(np.linalg.norm(view.plate_in_camera.translation_m))
    layer = image[v0:v1, u0:u1]
    plate_cover = scene.block_mean(on_plate.astype(np.float32), factor)[..., None]
    layer *= 1 - plate_cover
    layer += plate_cover * lit(PLATE, distance, lighting)
    for k, centre in enumerate(plate.dots_in_plate_m):
        if not view.painted[k]:
            continue
        inside = scene.squared_distance(xy, centre[:2]) <= DOT_RADIUS_M**2
        cover = scene.block_mean(inside.astype(np.float32), factor)[..., None]
        colour = lit(RED_DOT if k == 0 else GREEN_DOT, distance, lighting)
        layer += cover * (colour - lit(PLATE, distance, lighting))
    if view.glare_in_plate_m is not None:
        spot = np.exp(-scene.squared_distance(xy, view.glare_in_plate_m) / (2 * GLARE_SIGMA_M**2)) * on_plate
        layer += GLARE_PEAK * scene.block_mean(spot.astype(np.float32), factor)[..., None]


def draw_occluder(image, camera: Camera, plate: Plate, plate_in_camera: Transform, dot: int) -> None:
    """A grey finger-tip over dot ``dot`` (0-based), 1.8 dot radii across."""
    centre_m = plate_in_camera.apply(plate.dots_in_plate_m[dot])[0]
    centre = project_px(camera, centre_m)
    radius_px = 1.8 * DOT_RADIUS_M * camera.fx / centre_m[2]
    _disc(image, centre, radius_px, bgr(OCCLUDER))


def motion_blur(image, length_px: float, angle_rad: float):
    """Linear blur along ``angle_rad``; the kernel is symmetric so centroids stay put."""
    half = int(np.ceil(length_px / 2)) + 1
    kernel = np.zeros((2 * half + 1, 2 * half + 1), np.float32)
    dx, dy = 0.5 * length_px * np.cos(angle_rad), 0.5 * length_px * np.sin(angle_rad)
    a = (int(round((half - dx) * 16)), int(round((half - dy) * 16)))
    b = (int(round((half + dx) * 16)), int(round((half + dy) * 16)))
    cv2.line(kernel, a, b, 1.0, 1, cv2.LINE_AA, 4)
    kernel = 0.5 * (kernel + kernel[::-1, ::-1])
    return cv2.filter2D(image, -1, kernel / kernel.sum(), borderType=cv2.BORDER_REFLECT)


# PAL luminance bandwidth (~5 MHz) correlates neighbouring pixels along a line.
_LINE_KERNEL = np.array([[0.25, 0.5, 0.25]], np.float32) / np.sqrt(0.375)
# PAL chroma: ~1.3 MHz (a quarter of the luminance bandwidth) and averaged over two lines by the
# delay line, so colour noise comes in smooth horizontal streaks. BT.601 U, V to B, G, R:
_UV_TO_BGR = np.array([[2.032, 0.0], [-0.395, -0.581], [0.0, 1.140]], np.float32)
# The colour noise (grey levels) at which a still plate jitters as the thesis's camera did (Fig. 13:
# a 30-frame z range of about 1 cm at 1.1 m; docs/simulator.md): the twin's real-camera level.
THESIS_CHROMA_NOISE_SIGMA = 4.0


def _chroma_noise(shape, rng: np.random.Generator, sigma: float) -> np.ndarray:
    h, w = shape
    uv = rng.standard_normal((h // 2, w // 4, 2), dtype=np.float32) * np.float32(sigma)
    uv = cv2.resize(uv, (w, h), interpolation=cv2.INTER_LINEAR)
    return uv @ _UV_TO_BGR.T


def sensor(image, rng: np.random.Generator, noise_sigma: float, chroma_sigma: float) -> np.ndarray:
    """Flicker, luminance and chroma noise, and 8-bit quantisation (OpenCV saturates and rounds)."""
    if noise_sigma <= 0 and chroma_sigma <= 0:
        return cv2.convertScaleAbs(np.maximum(image, 0))
    gain = 1 + rng.normal(0, 0.004)
    luma = cv2.filter2D(rng.standard_normal(image.shape[:2], dtype=np.float32), -1, _LINE_KERNEL)
    noise = cv2.merge([luma, luma, luma]) * np.float32(noise_sigma)
    if chroma_sigma > 0:
        noise += _chroma_noise(image.shape[:2], rng, chroma_sigma)
    return cv2.addWeighted(image, gain, noise, 1.0, 0.0, dtype=cv2.CV_8U)
