"""Frame-named transforms: the inversions users of hand-eye tools report must raise here."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from spotcal.core.transforms import FrameMismatch, Transform, quat_to_matrix, rotvec_to_matrix


def _random(child, parent, seed):
    rng = np.random.default_rng(seed)
    return Transform.from_rotation_translation(
        Rotation.random(random_state=seed).as_matrix(), rng.normal(size=3), child, parent
    )


def test_composition_follows_the_names():
    camera_in_base = _random("camera", "base", 1)
    plate_in_camera = _random("plate", "camera", 2)
    plate_in_base = camera_in_base @ plate_in_camera
    assert plate_in_base.name == "plate_in_base"
    np.testing.assert_allclose(plate_in_base.matrix, camera_in_base.matrix @ plate_in_camera.matrix)


def test_composing_through_the_wrong_frame_raises():
    camera_in_base = _random("camera", "base", 1)
    plate_in_camera = _random("plate", "camera", 2)
    with pytest.raises(FrameMismatch, match="plate_in_camera @ camera_in_base"):
        plate_in_camera @ camera_in_base
    with pytest.raises(FrameMismatch):
        camera_in_base.inverse() @ plate_in_camera


def test_inverse_swaps_names_and_maps_points_back():
    camera_in_base = _random("camera", "base", 3)
    base_in_camera = camera_in_base.inverse()
    assert base_in_camera.name == "base_in_camera"
    points_in_camera = np.random.default_rng(0).normal(size=(5, 3))
    np.testing.assert_allclose(
        base_in_camera.apply(camera_in_base.apply(points_in_camera)), points_in_camera, atol=1e-12
    )


def test_comparing_different_transforms_raises():
    with pytest.raises(FrameMismatch):
        _random("camera", "base", 1).distance_to(_random("base", "camera", 1))


def test_quaternion_is_scalar_last():
    t = Transform.from_xyz_quat([1, 2, 3], [0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)], "effector", "base")
    np.testing.assert_allclose(t.rotation @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(t.quat_xyzw, [0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)], atol=1e-12)


def test_rvec_tvec_round_trip():
    t = _random("base", "camera", 4)
    back = Transform.from_rvec_tvec(t.rvec, t.translation_m, "base", "camera")
    np.testing.assert_allclose(back.matrix, t.matrix, atol=1e-12)


@pytest.mark.parametrize("bad", [np.eye(3), np.diag([1, 1, -1, 1.0]), np.vstack([np.eye(4)[:3], [1, 0, 0, 1]])])
def test_not_a_rigid_transform_is_refused(bad):
    with pytest.raises(ValueError, match="plate_in_effector"):
        Transform.from_matrix(bad, "plate", "effector")


def test_quaternions_become_scipys_matrices_to_the_last_bit():
    """Sessions are read without scipy.spatial, yet every pose is the matrix it was before."""
    rng = np.random.default_rng(7)
    quats = rng.normal(size=(2000, 4)) * rng.uniform(0.999, 1.001, (2000, 1))
    quats[:5] = [[0, 0, 0, 1], [1, 0, 0, 0], [0, 0, np.sin(np.pi / 8), np.cos(np.pi / 8)], [0.5] * 4, [-0.5] * 4]
    for q in quats:
        assert np.array_equal(quat_to_matrix(q), Rotation.from_quat(q).as_matrix())
    assert np.array_equal(
        quat_to_matrix([0, 0, np.sin(np.radians(45) / 2), np.cos(np.radians(45) / 2)]),
        Rotation.from_euler("z", 45, degrees=True).as_matrix(),
    )


def test_rotvec_to_matrix_is_scipys_to_the_last_bit():
    rng = np.random.default_rng(4)
    # angles from 1e-12 rad to past pi, on both sides of scipy's 1e-3 rad switch to its Taylor series
    rotvecs = rng.normal(size=(3000, 3)) * 10 ** rng.uniform(-12, 0.6, (3000, 1))
    rotvecs[:6] = [[0, 0, 0], [1e-3, 0, 0], [0, -1e-3 * (1 + 1e-12), 0], [0, 0, np.pi], [np.pi, 0, 0], [1e-20, 0, 0]]
    for v in rotvecs:
        assert np.array_equal(rotvec_to_matrix(v), Rotation.from_rotvec(v).as_matrix()), v
