"""Exercise 4: the plate pose from its four dots with OpenCV's planar PnP."""

import cv2

from spotcal.core.transforms import Transform


def plate_in_camera(dots_px, camera, plate):
    ok, rvec, tvec = cv2.solvePnP(
        plate.dots_in_plate_m, dots_px.reshape(4, 1, 2), camera.matrix, camera.dist_coeffs, flags=cv2.SOLVEPNP_IPPE
    )
    # solvePnP returns the transform that maps plate coordinates into the camera frame
    return Transform.from_rvec_tvec(rvec, tvec, "plate", "camera")
