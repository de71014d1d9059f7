"""The two shared real datasets as the engine's PointData (benchmarks/real_engine.py, tests/calibrate/test_real.py).

Not the front end: kuka2's chessboard detection here is a private stand-in so that the engine's
eye-in-hand path meets real data; the session format, detectors and intrinsics are the front
end's (issue 13 items 1-3).
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation

from spotcal.calibrate.points import PointData, point_data
from spotcal.calibrate.synthetic import board_points
from spotcal.core.camera import Camera

REAL = Path(os.environ.get("SPOTCAL_REAL", Path(__file__).resolve().parents[2] / "shared" / "real"))
# jin2023 SOURCE.md: the 3-D points lie on the pixel rays of this pinhole; pixels are undistorted.
JIN_CAMERA = Camera(width=1920, height=1200, fx=2408.251, fy=2407.885, cx=687.243, cy=562.714, dist=(0.0,) * 5)


def jin2023(folder: Path) -> tuple[PointData, Camera]:
    """51 poses: tcpEx.txt (mm, roll-pitch-yaw rad = scipy "xyz") as effector_in_base, 24 corners each."""
    tcp = np.loadtxt(folder / "robot" / "tcpEx.txt")
    effector = {}
    for pose, row in enumerate(tcp):
        matrix = np.eye(4)
        matrix[:3, :3] = Rotation.from_euler("xyz", row[3:]).as_matrix()
        matrix[:3, 3] = row[:3] / 1e3
        effector[pose] = matrix
    rows = []
    for pose in range(len(tcp)):
        values = np.loadtxt(folder / "pointUndistort" / f"{pose + 1}_undistort.txt")
        for point_xyz, point_uv in zip(values[0::2], values[1::2]):
            rows.append([pose, pose, int(point_uv[0]), point_uv[1], point_uv[2], *(point_xyz[1:] / 1e3)])
    points = pd.DataFrame(rows, columns=["frame", "pose", "point", "u", "v", "x", "y", "z"])
    return point_data(points, effector, board_points(6, 4, 0.03), "eye_to_hand"), JIN_CAMERA


KUKA_PATTERN = (17, 24)  # inner corners per row, per column (SOURCE.md: 18 x 25 squares)
KUKA_SQUARE_M = 0.015


def _angle_deg(rotation) -> float:
    return float(np.degrees(np.linalg.norm(Rotation.from_matrix(rotation).as_rotvec())))


def consistent_numbering(corners: list[np.ndarray], effector_in_base, board_m, camera_matrix) -> list[np.ndarray]:
    """Each view's corners in the first view's numbering: a chessboard's grid can come back turned
    by 180° (the numbering reversed), invisible in one view. A hand-eye invariant decides: the
    camera's rotation between two views equals the effector's (A X = X B keeps rotation angles),
    and the wrong numbering turns the camera's by 180° about the board normal."""

    def target_in_camera(pixels):
        ok, rvec, tvec = cv2.solvePnP(board_m, pixels, camera_matrix, None, flags=cv2.SOLVEPNP_IPPE)
        return Rotation.from_rotvec(rvec.ravel()).as_matrix()

    first = target_in_camera(corners[0])
    out = [corners[0]]
    for pixels, effector in zip(corners[1:], effector_in_base[1:]):
        arm = _angle_deg(effector_in_base[0][:3, :3].T @ effector[:3, :3])
        options = (pixels, pixels[::-1])
        mismatch = [abs(_angle_deg(first @ target_in_camera(p).T) - arm) for p in options]
        out.append(options[int(np.argmin(mismatch))])
    return out


def kuka2(folder: Path) -> tuple[PointData, Camera, float, int]:
    """28 poses of a 17 x 24 chessboard seen by a camera on the arm: detected corners (all 408 in
    every view, cv2.findChessboardCornersSB), numbered consistently (`consistent_numbering`),
    intrinsics from cv2.calibrateCamera on the same views. Returns the data, the camera, the
    calibrateCamera RMS (px) and how many views had their numbering reversed."""
    lines = (folder / "RobotPosesVec.txt").read_text().split("\n")
    effector = np.stack([np.array(line.split(), float).reshape(4, 4) for line in lines if line.strip()])
    images = [cv2.imread(str(folder / f"frame_{k:02d}.png"), cv2.IMREAD_GRAYSCALE) for k in range(1, len(effector) + 1)]
    detected = []
    for image in images:
        ok, corners = cv2.findChessboardCornersSB(
            image, KUKA_PATTERN, flags=cv2.CALIB_CB_EXHAUSTIVE | cv2.CALIB_CB_ACCURACY
        )
        if not ok:
            raise RuntimeError("a kuka2 view without the whole chessboard")
        detected.append(corners.reshape(-1, 2).astype(float))
    board = board_points(*KUKA_PATTERN, KUKA_SQUARE_M)
    height, width = images[0].shape
    guess = np.array([[width, 0, width / 2], [0, width, height / 2], [0, 0, 1.0]])
    ordered = consistent_numbering(detected, effector, board, guess)
    reversed_views = sum(not np.array_equal(a, b) for a, b in zip(detected, ordered))
    rms, matrix, dist, _, _ = cv2.calibrateCamera(
        [board.astype(np.float32)] * len(ordered), [p.astype(np.float32) for p in ordered], (width, height), None, None
    )
    camera = Camera(width, height, matrix[0, 0], matrix[1, 1], matrix[0, 2], matrix[1, 2], tuple(dist.ravel()[:5]))
    rows = [[i, i, k, *p] for i, pixels in enumerate(ordered) for k, p in enumerate(pixels)]
    points = pd.DataFrame(rows, columns=["frame", "pose", "point", "u", "v"])
    data = point_data(points, dict(enumerate(effector)), board, "eye_in_hand")
    return data, camera, float(rms), reversed_views
