"""The thesis's three calibration methods and the incremental PnP (§4.1-4.2) on synthetic pixels of a
known geometry."""

import numpy as np
import pytest

from fixtures.lab import CAMERA, DOTS, NO_NOISE, PLATE, session_data, within
from spotcal.calibrate import refine
from spotcal.core.pnp import solve_pnp
from spotcal.core.transforms import FrameMismatch, Transform
from spotcal.thesis import methods


def test_pnp_result_is_read_as_base_in_camera_and_inverted_once():
    truth, _, data = session_data(0, NO_NOISE)
    points = methods.centres_in_base(data, PLATE.in_effector)
    import cv2

    _, rvec, tvec = cv2.solvePnP(points, data.centre_px, CAMERA.matrix, CAMERA.dist_coeffs, flags=cv2.SOLVEPNP_SQPNP)
    assert within(methods.solve_centres_pnp(points, data.centre_px, CAMERA), truth, 0.01, 1e-3)
    swapped = Transform.from_rvec_tvec(rvec, tvec, "camera", "base")  # the classic hand-eye misreading
    assert not within(swapped, truth, 100, 10)
    base_in_camera = solve_pnp(points, data.centre_px, CAMERA, "sqpnp", "base", refine=False)
    plate_in_base = data.effector(0) @ PLATE.in_effector
    assert (base_in_camera @ plate_in_base).name == "plate_in_camera"
    with pytest.raises(FrameMismatch):
        base_in_camera.inverse() @ plate_in_base.inverse()


@pytest.mark.parametrize("name", ["method1", "method2", "method3"])
def test_every_method_recovers_a_noise_free_geometry(name):
    truth, _, data = session_data(1, NO_NOISE)
    estimate = {
        "method1": lambda: methods.method1_pose_based(data, CAMERA, DOTS, PLATE.in_effector, False),
        "method2": lambda: methods.method2_point_pairs(data, PLATE.in_effector),
        "method3": lambda: methods.method3_centres_pnp(data, CAMERA, PLATE.in_effector),
    }[name]()
    assert within(estimate.sensor, truth, 0.01, 1e-3)


def test_robot_world_hand_eye_finds_camera_and_plate_in_effector():
    true_plate = Transform.from_matrix(
        refine.perturbed(PLATE.in_effector.matrix, np.r_[0.05, -0.03, 0.02, 0.004, 0.003, -0.005]), "plate", "effector"
    )
    truth, _, data = session_data(2, NO_NOISE, plate=true_plate)
    estimate = methods.method1_pose_based(data, CAMERA, DOTS, PLATE.in_effector, estimate_plate=True)
    assert within(estimate.sensor, truth, 0.01, 1e-3)
    assert within(estimate.mount, true_plate, 0.01, 1e-3)


def test_incremental_starts_at_the_fourth_pose_and_converges():
    truth, _, data = session_data(3)
    steps = methods.incremental(data, CAMERA, PLATE.in_effector)
    assert [len(s.poses_used) for s in steps] == list(range(4, 18))  # §4.2: from the 4th stored pose on
    assert within(steps[-1].sensor, truth, 2.0, 0.2)
