"""What the export rule calls: the answer of calibration.json in the forms robot software takes."""

from __future__ import annotations

from pathlib import Path

from ..core.io import read_json, write_text, write_yaml
from .answer import CONVENTION_TEXT, Frames, controller_document, pose_document, ros_command, ros_launch, sensor_pose
from .correction import correction_document, plain_calibration

# The ROS names of the frame the answer is given in, per that frame (REP 105: base_link, tool0).
DEFAULT_PARENTS = {"base": "base_link", "effector": "tool0"}
# Each export file and where it goes (README.txt and the report list them).
EXPORTS = {
    "static_transform.launch.py": ["ROS 2 launch file: ros2 launch ./static_transform.launch.py"],
    "static_transform.sh": ["the same as one command (ros2 run tf2_ros static_transform_publisher ...)"],
    "camera_pose.yaml": ["translation (m), quaternion (x, y, z, w), roll-pitch-yaw (deg) and the 1 sigma"],
    "controller.yaml": [
        "position in mm with the rotation in each controller's convention:",
        "kuka-abc (KUKA A, B, C), fanuc-wpr (FANUC W, P, R), quat-wxyz (ABB q1..q4),",
        "rotvec (Universal Robots, radians), rpy-deg, zyx-deg, rpy-rad, quat-xyzw (ROS)",
    ],
    "arm_correction.yaml": [
        "the arm model the calibration chose: how to correct a reading (spotcal correct-pose),",
        "and the answer for corrected readings; the files above are for the readings as reported",
    ],
}
_LISTING = "\n".join(
    f"  {name if k == 0 else '':<29}{line}" for name, lines in EXPORTS.items() for k, line in enumerate(lines)
)
README = """The calibration of session {session} for robot software ({pose}).

{convention}.

{listing}

Frames: {child} in {parent}; rename them in config/config.yaml: `export: {{frame_id: ..., child_frame_id: ...}}`.
"""


def export_answer(
    calibration,
    launch,
    command,
    pose_yaml,
    controller,
    readme,
    arm_correction,
    frame_id: str | None = None,
    child_frame_id: str = "camera_optical_frame",
) -> list[Path]:
    """The export files and their README from ``calibration`` (calibration.json); ``frame_id``:
    the receiving software's name of the base (eye-to-hand) or flange/tool frame (eye-in-hand).
    The four robot-software files hold the plain answer (for the readings as the arm reports them),
    ``arm_correction`` the arm model and the answer for readings it corrects (`correction`)."""
    recommended = read_json(calibration, "run the calibrate stage first")
    found = plain_calibration(recommended)
    pose = sensor_pose(found)
    frames = Frames(frame_id or DEFAULT_PARENTS[pose.parent], child_frame_id)
    session = str(found.get("session", ""))
    text = README.format(
        listing=_LISTING,
        session=session,
        pose=pose.name,
        convention=CONVENTION_TEXT[0].upper() + CONVENTION_TEXT[1:],
        child=frames.child,
        parent=frames.parent,
    )
    return [
        write_text(launch, ros_launch(pose, frames, session)),
        write_text(command, "#!/bin/sh\n# " + CONVENTION_TEXT + "\n" + ros_command(pose, frames) + "\n"),
        write_yaml(pose_yaml, pose_document(found, frames)),
        write_yaml(controller, controller_document(pose)),
        write_text(readme, text),
        write_yaml(arm_correction, correction_document(recommended)),
    ]
