"""The lab's geometry: rays through pixels."""

import numpy as np
import pytest

from spotcal.core.camera import Camera
from spotcal.core.rays import rays_at
from spotcal.sim import scene

# a small image with the thesis camera's distortion (Camera()), so that the whole-image map is quick
LENS = Camera(width=96, height=72, fx=136.3, fy=141.1, cx=52.0, cy=25.9)


def _same_bits(a, b):
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


def test_rays_at_a_few_positions_are_the_whole_image_maps():
    """`rays_at` interpolates the same per-pixel rays as `rays`, also at and beyond the image edges."""
    camera = Camera(width=64, height=48, fx=80.0, fy=82.0, cx=30.0, cy=25.0)
    u = np.random.default_rng(0).uniform(-2, 66, 500)
    v = np.random.default_rng(1).uniform(-2, 50, 500)
    u[:4], v[:4] = [0, 63, 63, 12.5], [0, 47, 3.25, 47]
    assert np.abs(rays_at(camera, u, v) - scene.rays(camera, u, v)).max() < 1e-15
    assert rays_at(camera, u[:6].reshape(2, 3), v[:6].reshape(2, 3)).shape == (2, 3, 3)


def test_squared_distance_is_the_sum_over_the_last_axis_bit_for_bit():
    # the renders must keep their bytes: the plate's dots are tested with it
    xy = np.random.default_rng(3).normal(scale=0.1, size=(300, 200, 2))
    xy[::17, ::5] = np.nan  # rays that miss the plane
    point = np.array([0.0125, -0.0375])
    assert np.array_equal(scene.squared_distance(xy, point), np.sum((xy - point) ** 2, axis=-1), equal_nan=True)


@pytest.mark.parametrize("factor", [1, 2, 3, 4, 8])
def test_sub_pixel_rays_are_the_interpolated_rays_bit_for_bit(factor):
    """The renders keep their bytes: the same numbers as `rays` at those positions, border pixels too."""
    rng = np.random.default_rng(factor)
    rows, cols = rng.integers(0, LENS.height, 400), rng.integers(0, LENS.width, 400)
    rows[:4], cols[:4] = [0, LENS.height - 1, 1, LENS.height - 2], [LENS.width - 1, 0, 1, LENS.width - 2]
    du, dv = scene.subpixel_offsets(factor)
    expected = scene.rays(LENS, cols[:, None] + du, rows[:, None] + dv)
    assert _same_bits(scene.subpixel_rays(LENS, rows, cols, factor), expected)


def test_a_box_of_sub_samples_is_laid_out_as_the_pixels_and_their_offsets():
    factor, (u0, v0, u1, v1) = 4, (0, 5, 7, 9)  # on the image's left edge
    offsets = (np.arange(factor) + 0.5) / factor - 0.5
    us = (np.arange(u0, u1)[:, None] + offsets).ravel()
    vs = (np.arange(v0, v1)[:, None] + offsets).ravel()
    expected = scene.rays(LENS, *np.meshgrid(us, vs))
    assert _same_bits(scene.supersample_rays(LENS, (u0, v0, u1, v1), factor), expected)
    # a plate beyond the image's right edge: its clipped box is empty, as its sample grid was
    assert scene.supersample_rays(LENS, (LENS.width + 5, 3, LENS.width, 9), factor).shape == (6 * factor, 0, 3)


def test_rays_at_pixel_centres_are_the_map_bit_for_bit():
    expected = scene.rays(LENS, *np.meshgrid(np.arange(LENS.width), np.arange(LENS.height)))
    assert _same_bits(scene.pixel_rays(LENS), expected)
