"""The answer in the forms robot software takes: a ROS 2 static transform (launch file and the one-line
command), a YAML with the 1σ, and millimetres with each controller's rotation convention.

The camera frame is OpenCV's optical frame: z along the viewing direction, x to the right of the
image, y down it. ROS names such a frame ``*_optical_frame``; a ROS ``camera_link`` (x forward,
y left, z up, REP 103) is a different frame.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core.io import FLOAT_FORMAT
from ..core.rotations import CONVENTIONS, columns, from_matrices
from ..core.transforms import Transform

# The answer's key in calibration.json per setup, and the frame it is given in.
SENSOR_KEYS = {"camera_in_base": "base", "camera_in_effector": "effector"}
CONVENTION_TEXT = (
    "camera is the OpenCV optical frame: z along the viewing direction, x to the right of the image, "
    "y down it (ROS: a *_optical_frame, not camera_link)"
)


@dataclass(frozen=True)
class Frames:
    """What the receiving software calls the two frames (ROS tf names)."""

    parent: str  # the robot base (eye-to-hand) or its flange/tool frame (eye-in-hand)
    child: str = "camera_optical_frame"


def sensor_key(calibration: dict) -> str:
    """Which answer a calibration.json holds: "camera_in_base" (eye-to-hand) or "camera_in_effector"."""
    for key in SENSOR_KEYS:
        if key in calibration:
            return key
    raise KeyError(f"calibration.json has none of {', '.join(SENSOR_KEYS)}")


def sensor_pose(calibration: dict) -> Transform:
    """The answer of a calibration.json: camera_in_base (eye-to-hand) or camera_in_effector (eye-in-hand)."""
    key = sensor_key(calibration)
    return Transform.from_matrix(calibration[key], "camera", SENSOR_KEYS[key])


def _number(value: float) -> str:
    return format(0.0 if value == 0 else float(value), FLOAT_FORMAT)


def ros_arguments(pose: Transform, frames: Frames) -> list[str]:
    """static_transform_publisher's arguments (ROS 2 Humble and later, named flags)."""
    x, y, z = pose.translation_m
    qx, qy, qz, qw = pose.quat_xyzw
    values = {"x": x, "y": y, "z": z, "qx": qx, "qy": qy, "qz": qz, "qw": qw}
    flags = [item for name, value in values.items() for item in (f"--{name}", _number(value))]
    return [*flags, "--frame-id", frames.parent, "--child-frame-id", frames.child]


def ros_command(pose: Transform, frames: Frames) -> str:
    """The one line that publishes the answer in ROS 2."""
    return " ".join(["ros2", "run", "tf2_ros", "static_transform_publisher", *ros_arguments(pose, frames)])


def ros_launch(pose: Transform, frames: Frames, session: str) -> str:
    """A ROS 2 Python launch file publishing the answer as a static transform."""
    arguments = ",\n                ".join(repr(a) for a in ros_arguments(pose, frames))
    return (
        f'"""The pose of {frames.child} in {frames.parent} from spotcal session {session!r}.\n\n'
        f"{CONVENTION_TEXT}.\n"
        f'"""\n\nfrom launch import LaunchDescription\nfrom launch_ros.actions import Node\n\n\n'
        f"def generate_launch_description():\n    return LaunchDescription([\n        Node(\n"
        f'            package="tf2_ros",\n            executable="static_transform_publisher",\n'
        f'            name="spotcal_{session}",\n            arguments=[\n                {arguments},\n'
        f"            ],\n        ),\n    ])\n"
    )


def pose_document(calibration: dict, frames: Frames) -> dict:
    """The answer with its 1σ: translation (m), quaternion, roll-pitch-yaw, what each number means."""
    pose = sensor_pose(calibration)
    sigma = calibration.get("uncertainty") or {}
    qx, qy, qz, qw = pose.quat_xyzw
    roll, pitch, yaw = from_matrices(pose.rotation, "rpy-deg")[0]
    return {
        "session": calibration.get("session"),
        "pose": pose.name,
        "frame_id": frames.parent,
        "child_frame_id": frames.child,
        "convention": CONVENTION_TEXT + "; p_parent = R p_child + t",
        "translation_m": {"x": pose.translation_m[0], "y": pose.translation_m[1], "z": pose.translation_m[2]},
        "rotation_quaternion_xyzw": {"x": qx, "y": qy, "z": qz, "w": qw},
        "rotation_rpy_deg": {"roll": roll, "pitch": pitch, "yaw": yaw},
        "sigma_1": {
            "translation_mm": dict(zip("xyz", sigma.get("translation_mm") or [None] * 3)),
            "rotation_deg": dict(zip("xyz", sigma.get("rotation_deg") or [None] * 3)),
            "meaning": f"1 sigma per axis of {frames.parent}: shifts of the camera position, and small rotations "
            "about those axes (not of the roll, pitch, yaw angles)",
        },
    }


def controller_document(pose: Transform) -> dict:
    """Per rotation convention (`spotcal.core.rotations`): the position in mm and the convention's numbers."""
    x, y, z = pose.translation_m * 1e3
    return {
        convention: {
            "x_mm": x,
            "y_mm": y,
            "z_mm": z,
            **dict(zip(columns(convention), from_matrices(pose.rotation, convention)[0])),
        }
        for convention in CONVENTIONS
    }
