"""The one lens model (spotcal.core.camera): projection and its inverse agree everywhere in the image."""

import numpy as np

from spotcal.core.camera import Camera, distort_px, pinhole_rays, project_px, project_px_jacobian, rays, undistort_px

CAMERA = Camera()  # thesis Appendix C: strong k2, a principal point far from the centre


def test_undistort_inverts_distort_to_a_nanopixel_over_the_whole_image():
    u, v = np.meshgrid(np.linspace(0, CAMERA.width - 1, 40), np.linspace(0, CAMERA.height - 1, 30))
    pixels = np.stack([u, v], axis=-1)
    assert np.abs(distort_px(CAMERA, undistort_px(CAMERA, pixels)) - pixels).max() < 1e-9


def test_a_ray_projects_back_to_its_pixel_and_keeps_the_shape():
    pixels = np.array([[[10.0, 20.0], [700.0, 500.0]], [[416.2, 207.4], [0.0, 575.0]]])
    through = rays(CAMERA, pixels)
    assert through.shape == (2, 2, 3) and np.all(through[..., 2] == 1)
    assert np.abs(project_px(CAMERA, 1.3 * through) - pixels).max() < 1e-9
    assert project_px(CAMERA, through[0, 0]).shape == (2,)


def test_without_distortion_the_model_is_the_pinhole():
    pinhole = Camera(dist=(0.0, 0.0, 0.0, 0.0, 0.0))
    pixels = np.array([[5.0, 7.0], [600.0, 400.0]])
    np.testing.assert_allclose(undistort_px(pinhole, pixels), pixels, atol=1e-12)
    np.testing.assert_allclose(rays(pinhole, pixels), pinhole_rays(pinhole, pixels), atol=1e-15)


def test_the_projections_derivative_is_the_central_differences():
    points = np.random.default_rng(2).normal(size=(4, 5, 3)) * [0.2, 0.15, 0.1] + [0, 0, 0.9]
    pixels, derivative = project_px_jacobian(CAMERA, points)
    assert np.array_equal(pixels, project_px(CAMERA, points)) and derivative.shape == (4, 5, 2, 3)
    step = 1e-6
    central = [
        (project_px(CAMERA, points + step * e) - project_px(CAMERA, points - step * e)) / (2 * step) for e in np.eye(3)
    ]
    np.testing.assert_allclose(derivative, np.stack(central, axis=-1), rtol=1e-6, atol=1e-4)
