"""The four-dot plate as it is made: its outline, the dots' radius and the paint's colours, which
the simulator renders and the target sheet prints (the dots' positions: `spotcal.session.model.Plate`).

Colours are given in the thesis's HSV units (hue in degrees, S and V 0..255) so that they can be
read against the detection boxes of thesis Table 3 (spotcal.session.Detection).
"""

from __future__ import annotations

import cv2
import numpy as np

DOT_RADIUS_M = 0.0075  # 1.5 cm dots: 35..2000 px areas from 0.4 m to 1.2 m (thesis size filter)
# The plate outline is a square parallel to the dot square, 1.45 cm wider than the dots on
# every side, so the gripper and the belt never touch a dot region.
PLATE_HALF_DIAGONAL_M = 0.0707
# (hue deg, S, V): green and red inside the Table 3 boxes, the plate outside both.
GREEN_DOT = (92.0, 165.0, 160.0)
RED_DOT = (4.0, 175.0, 125.0)
PLATE = (220.0, 40.0, 26.0)


def plate_outline_in_plate_m() -> np.ndarray:
    r = PLATE_HALF_DIAGONAL_M
    return np.array([[r, 0, 0], [0, r, 0], [-r, 0, 0], [0, -r, 0]])


def bgr(hsv_deg) -> np.ndarray:
    """One colour, thesis HSV units -> float BGR 0..255."""
    h, s, v = hsv_deg
    pixel = np.array([[[h % 360.0, s / 255.0, v / 255.0]]], np.float32)
    return cv2.cvtColor(pixel, cv2.COLOR_HSV2BGR)[0, 0] * 255.0
