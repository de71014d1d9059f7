"""The lab's geometry: rays through pixels."""

import numpy as np

from spotcal.core.camera import Camera
from spotcal.sim import scene


def test_rays_at_a_few_positions_are_the_whole_image_maps():
    """`rays_at` interpolates the same per-pixel rays as `rays`, also at and beyond the image edges."""
    camera = Camera(width=64, height=48, fx=80.0, fy=82.0, cx=30.0, cy=25.0)
    u = np.random.default_rng(0).uniform(-2, 66, 500)
    v = np.random.default_rng(1).uniform(-2, 50, 500)
    u[:4], v[:4] = [0, 63, 63, 12.5], [0, 47, 3.25, 47]
    assert np.abs(scene.rays_at(camera, u, v) - scene.rays(camera, u, v)).max() < 1e-15
    assert scene.rays_at(camera, u[:6].reshape(2, 3), v[:6].reshape(2, 3)).shape == (2, 3, 3)


def test_squared_distance_is_the_sum_over_the_last_axis_bit_for_bit():
    # the renders must keep their bytes: the plate's dots are tested with it
    xy = np.random.default_rng(3).normal(scale=0.1, size=(300, 200, 2))
    xy[::17, ::5] = np.nan  # rays that miss the plane
    point = np.array([0.0125, -0.0375])
    assert np.array_equal(scene.squared_distance(xy, point), np.sum((xy - point) ** 2, axis=-1), equal_nan=True)
