"""The thesis's lab as the simulator builds it and the planner assumes it, when nothing better is
known: the camera rig (thesis Table 2), the table, the rules a pose keeps to, and how well the arm
reports where it is.

The lab camera is about 1.19 m above the base plane, 0.77 m in front of the shoulder axis, looking
straight down with camera x along base y and camera y along base x, so that G_x = 0.77 + C_y,
G_y = C_x, G_z = 1.19 - C_z.
"""

from __future__ import annotations

from .transforms import Transform

CAMERA_HEIGHT_M = 1.19
CAMERA_AHEAD_M = 0.77
LAB_CAMERA_IN_BASE = Transform.from_rotation_translation(
    [[0, 1, 0], [1, 0, 0], [0, 0, -1]], [CAMERA_AHEAD_M, 0.0, CAMERA_HEIGHT_M], "camera", "base"
)
TABLE_Z_M = -0.05  # table and belt surface in the base frame (shoulder axis at z = 0)
IMAGE_MARGIN_PX = 15  # the plate and its dots stay this far inside the image
MAX_FACING_DEG = 25.0  # the plate's normal at most this far from the direction to the camera
# What the robot reports: 1 sigma per axis, per pose.
REPEATABILITY_M = 0.0002
REPEATABILITY_DEG = 0.02
