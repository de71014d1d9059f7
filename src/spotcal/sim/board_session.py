"""A board scenario rendered and written as a spotcal-session/2 folder with truth (docs/simulator.md).

Frames are 8-bit greyscale PNGs (a board has no colour): the lab rendered in colour as for the
plate, through the same sensor model, then turned grey. Truth: truth.yaml (the rig, the true mount,
every pose) and truth_points.csv (the true distorted pixel of every board point in every frame).
"""

from __future__ import annotations

import cv2
import numpy as np
import pandas as pd

from ..core.camera import project_px
from ..session.model import FORMAT_2
from ..session.targets import MOUNT_KEY
from . import render
from .arm import URDF
from .board_render import draw_board
from .boards import BoardPose, BoardScenario, mount_can_be_known
from .files import FrameWriter, camera_block, matrix
from .options import Options
from .scenarios import stream


def _camera_in_base(sc: BoardScenario, pose: BoardPose):
    return sc.rig if sc.setup == "eye_to_hand" else pose.effector_in_base @ sc.rig


def _pose_image(sc: BoardScenario, pose: BoardPose, seed: int, opts: Options, fixed_background) -> np.ndarray:
    camera_in_base = _camera_in_base(sc, pose)
    if fixed_background is not None:
        image = fixed_background.copy()
    else:  # the camera moves: the same table, seen from here
        image = render.background(sc.camera, camera_in_base, stream(seed, "background"))
    if pose.arm_points_in_camera_m is not None:
        render.draw_arm(image, sc.camera, pose.arm_points_in_camera_m)
    distance = float(np.linalg.norm(pose.target_in_camera.translation_m))
    gain = (render.LIGHT_REFERENCE_M / distance) ** 0.25 if opts.lighting else 1.0
    draw_board(image, sc.camera, sc.target, pose.target_in_camera, opts.supersample, gain)
    return image


def render_frames(sc: BoardScenario, seed: int, opts: Options, writer: FrameWriter) -> pd.DataFrame:
    """Write every frame; return truth_points (one row per frame and point)."""
    fixed = None
    if sc.setup == "eye_to_hand":
        fixed = render.background(sc.camera, sc.rig, stream(seed, "background"))
    falloff = render.lamp_falloff(sc.camera) if opts.lighting else np.float32(1.0)
    noise_rng = stream(seed, "sensor")
    parts, frame = [], 0
    for pose in sc.poses:
        still = _pose_image(sc, pose, seed, opts, fixed) * falloff
        truth = _point_pixels(sc, pose)
        for _ in range(sc.frames_per_pose):
            colour = render.sensor(still, noise_rng, opts.noise_sigma, opts.chroma_noise_sigma)
            writer.write(frame, cv2.cvtColor(colour, cv2.COLOR_BGR2GRAY))
            parts.append(truth.assign(frame=frame))
            frame += 1
    return pd.concat(parts, ignore_index=True)[["frame", "point", "u", "v", "visible"]]


def _point_pixels(sc: BoardScenario, pose: BoardPose) -> pd.DataFrame:
    px = project_px(sc.camera, pose.target_in_camera.apply(sc.target.points_m))
    inside = (px[:, 0] >= -0.5) & (px[:, 0] <= sc.camera.width - 0.5)
    inside &= (px[:, 1] >= -0.5) & (px[:, 1] <= sc.camera.height - 0.5)
    return pd.DataFrame({"point": np.arange(len(px)), "u": px[:, 0], "v": px[:, 1], "visible": inside.astype(int)})


def truth_document(sc: BoardScenario, opts: Options) -> dict:
    rig = "camera_in_base" if sc.setup == "eye_to_hand" else "camera_in_effector"
    mount = "target_in_effector" if sc.setup == "eye_to_hand" else "target_in_base"
    other = "target_in_base" if sc.setup == "eye_to_hand" else "camera_in_base"
    poses = {}
    for pose in sc.poses:
        moving = pose.effector_in_base @ sc.target.mount if sc.setup == "eye_to_hand" else _camera_in_base(sc, pose)
        poses[pose.pose] = {
            "target_in_camera": matrix(pose.target_in_camera),
            "effector_in_base": matrix(pose.effector_in_base),
            other: matrix(moving),
            "q_true": [round(float(q), 12) for q in pose.q_true_rad],
        }
    return {
        "scenario": sc.name,
        "setup": sc.setup,
        "camera": camera_block(sc.camera),
        rig: matrix(sc.rig),
        mount: matrix(sc.target.mount),
        "poses": poses,
        "noise": opts.record(sc.name),
    }


def session_document(sc: BoardScenario, seed: int, opts: Options) -> dict:
    known = opts.in_effector_known and mount_can_be_known(sc.target)
    target = {**sc.spec, MOUNT_KEY[sc.setup]: matrix(sc.stated_mount), "mount_known": known}
    doc = {
        "format": FORMAT_2,
        "kind": "calibration",
        "description": f"simulated '{sc.name}' {sc.setup} session (spotcal.sim, seed {seed}); truth in truth.yaml",
        "setup": sc.setup,
    }
    if opts.camera_in_session:
        doc["camera"] = camera_block(sc.camera)
    doc["target"] = target
    doc["robot"] = {"urdf": URDF, "frame": "effector"}
    doc["simulation"] = {"scenario": sc.name, "seed": seed, "options": opts.record(sc.name)}
    return doc
