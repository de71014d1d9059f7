"""What the figures and pages call the methods and statuses that the tables name by identifier.

The identifiers stay in the files (calibration.json, localise_accuracy.csv, frames.csv); a reader
sees `label` of them. One mapping for every stage, so that a method has the same name everywhere.
"""

from __future__ import annotations

METHOD_LABELS = {
    # localise: the dots in the camera frame (docs/localisation.md)
    "nm_thesis": "§3.2 (Nelder–Mead, thesis start)",
    "nm_thesis_no_distortion": "§3.2 without undistortion (as the thesis)",
    "nm_thesis_ippe_starts": "§3.2 with IPPE starts too",
    "ippe_square": "OpenCV IPPE-square",
    "appendix_b": "Appendix B from the §3.2 dots",
    # the thesis's methods of a four-dot session (docs/thesis.md)
    "method1_pose_based": "thesis method 1 (plate poses)",
    "method2_point_pairs": "thesis method 2 (point pairs)",
    "method3_centres_pnp": "thesis method 3 (centres, PnP)",
    # calibrate, any target: OpenCV's closed forms and the fits
    "hand_eye_tsai": "OpenCV hand-eye, Tsai",
    "hand_eye_park": "OpenCV hand-eye, Park",
    "hand_eye_horaud": "OpenCV hand-eye, Horaud",
    "hand_eye_andreff": "OpenCV hand-eye, Andreff",
    "hand_eye_daniilidis": "OpenCV hand-eye, Daniilidis",
    "robot_world_shah": "OpenCV robot-world, Shah",
    "robot_world_li": "OpenCV robot-world, Li",
    "reprojection_ls": "reprojection least squares",
    "points_3d_ls": "3-D points least squares",
    "maximum_likelihood": "maximum likelihood with the noise model",
    # calibrate: the arm's own error models (calibrate.arm)
    "plain": "no arm model",
    "target_scale": "target scale",
    "affine": "affine position",
    "affine_rotation": "affine position and rotation",
}
STATED_MOUNT = ", stated mount"  # a closed form given the session's mount (calibrate.point_pipeline)


def label(identifier: str) -> str:
    """A method's name for readers; any other identifier (a frame status) with spaces for underscores."""
    if identifier.endswith(STATED_MOUNT):
        return label(identifier[: -len(STATED_MOUNT)]) + STATED_MOUNT
    return METHOD_LABELS.get(identifier, identifier.replace("_", " "))
