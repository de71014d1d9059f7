"""simulate_session: one scenario, rendered and written as a session folder with truth: the four-dot
scenarios as spotcal-session/1, the board ones as /2 (`board_session`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..core.camera import Camera, project_px
from ..core.plate import PLATE_HALF_DIAGONAL_M
from ..core.tables import dots_as_rows
from ..session.model import FORMAT
from ..session.write import write_session_files
from . import board_session, render, scene
from .arm import URDF
from .boards import board_camera, board_scenario
from .files import FrameWriter, camera_block, matrix, poses_table
from .options import BOARD_SCENARIOS, Options
from .scenarios import SCENARIOS, Scenario, stream

SCENARIO_NAMES = (*SCENARIOS, *BOARD_SCENARIOS)


@dataclass
class FrameEvent:
    """Per-frame happenings: the dot hidden by an occluder (0-based) and the blur direction."""

    occluded: int | None = None
    blur_angle_rad: float | None = None


def simulate_session(out_dir, scenario: str = "lab", seed: int = 0, threads: int = 1, **options) -> Path:
    """Render ``scenario`` into ``out_dir`` (created) and return it; same seed, same bytes, whatever
    the ``threads`` writing its frames.

    ``options`` are the fields of `spotcal.sim.options.Options` (docs/simulator.md).
    """
    if scenario not in SCENARIO_NAMES:
        raise ValueError(f"unknown scenario {scenario!r}; known: {', '.join(SCENARIO_NAMES)}")
    opts = Options.from_keywords(**options)
    out = _fresh_folder(Path(out_dir))
    if scenario in BOARD_SCENARIOS:
        return _board_session(out, scenario, seed, opts, threads)
    sc = SCENARIOS[scenario](Camera(), seed, opts)
    with FrameWriter(out, threads) as writer:
        dots = _render_frames(sc, seed, opts, writer)
    poses = poses_table(sc.poses, sc.frames_per_pose)
    truth = {"truth_dots.csv": dots, "truth_points.csv": dots_as_points(dots), "truth.yaml": _truth(sc, opts)}
    return write_session_files(out, _session_yaml(sc, scenario, seed, opts), poses, truth, as_given=True)


def dots_as_points(dots: pd.DataFrame) -> pd.DataFrame:
    """truth_points.csv of a four-dot session (every target's form: frame, point, u, v, visible)
    from its truth_dots.csv table: dots 1..4 as points 0..3, as the detector numbers them."""
    points = dots_as_rows(dots, ["frame"], {"u": "u{k}", "v": "v{k}", "visible": "visible{k}"})
    return points.sort_values(["frame", "point"], kind="stable").reset_index(drop=True)


def _fresh_folder(out: Path) -> Path:
    frames_dir = out / "frames"
    frames_dir.mkdir(parents=True, exist_ok=True)
    for stale in frames_dir.glob("*.png"):
        stale.unlink()
    return out


def _board_session(out: Path, scenario: str, seed: int, opts: Options, threads: int) -> Path:
    sc = board_scenario(scenario, board_camera(opts.megapixels), seed, opts)
    with FrameWriter(out, threads) as writer:
        points = board_session.render_frames(sc, seed, opts, writer)
    poses = poses_table(sc.poses, sc.frames_per_pose)
    truth = {"truth_points.csv": points, "truth.yaml": board_session.truth_document(sc, opts)}
    return write_session_files(out, board_session.session_document(sc, seed, opts), poses, truth, as_given=True)


def _views(sc: Scenario, seed: int, opts: Options) -> list[render.PoseView]:
    rng = stream(seed, "glare")
    painted = tuple(k + 1 != opts.missing_dot for k in range(4))
    views = []
    for pose in sc.poses:
        glare = None
        if opts.glare:  # anywhere on the plate, so it covers a dot at some poses only
            glare = rng.uniform(-1, 1, 2) * 0.8 * PLATE_HALF_DIAGONAL_M
        views.append(render.PoseView(pose.plate_in_camera, pose.arm_points_in_camera_m, painted, glare))
    return views


def _events(sc: Scenario, seed: int, opts: Options) -> list[FrameEvent]:
    rng = stream(seed, "events")
    events = []
    for _ in sc.poses:
        angle = rng.uniform(0, np.pi)
        for k in range(sc.frames_per_pose):
            event = FrameEvent()
            if rng.random() < opts.occluded_frames:
                event.occluded = int(rng.integers(4))
            if k == 0 and opts.motion_blur_px > 0:
                event.blur_angle_rad = angle
            events.append(event)
    return events


def _pose_image(sc: Scenario, view: render.PoseView, base: np.ndarray, falloff, opts: Options) -> np.ndarray:
    """The noise-free picture at one pose: background, arm, plate, lamp fall-off."""
    image = base.copy()
    if view.arm_points_in_camera_m is not None:
        render.draw_arm(image, sc.camera, view.arm_points_in_camera_m)
    render.draw_plate(image, sc.camera, sc.plate, view, opts.supersample, opts.lighting)
    return image * falloff


def _frame_image(sc: Scenario, still: np.ndarray, view: render.PoseView, event: FrameEvent, opts: Options):
    image = still
    if event.occluded is not None:
        image = still.copy()
        render.draw_occluder(image, sc.camera, sc.plate, view.plate_in_camera, event.occluded)
    if event.blur_angle_rad is not None:
        image = render.motion_blur(image, opts.motion_blur_px, event.blur_angle_rad)
    return image


def _render_frames(sc: Scenario, seed: int, opts: Options, writer: FrameWriter) -> pd.DataFrame:
    """Write every frame; return truth_dots (one row per frame)."""
    base = render.background(sc.camera, sc.camera_in_base, stream(seed, "background"))
    render.add_stray_objects(base, sc.camera, sc.camera_in_base, stream(seed, "stray"), opts.stray_objects)
    falloff = render.lamp_falloff(sc.camera) if opts.lighting else np.float32(1.0)
    noise_rng = stream(seed, "sensor")
    events = iter(_events(sc, seed, opts))
    rows = []
    for view in _views(sc, seed, opts):
        still = _pose_image(sc, view, base, falloff, opts)
        truth = _dot_pixels(sc, view.plate_in_camera)
        for _ in range(sc.frames_per_pose):
            event, frame = next(events), len(rows)
            image = render.sensor(
                _frame_image(sc, still, view, event, opts), noise_rng, opts.noise_sigma, opts.chroma_noise_sigma
            )
            writer.write(frame, image)
            visible = {f"visible{k + 1}": int(view.painted[k] and event.occluded != k) for k in range(4)}
            rows.append({"frame": frame, **truth, **visible})
    return pd.DataFrame(rows)


def _dot_pixels(sc: Scenario, plate_in_camera) -> dict:
    points = np.vstack([scene.dots_in_camera_m(sc.plate, plate_in_camera), plate_in_camera.translation_m])
    px = project_px(sc.camera, points)
    names = [f"{axis}{k}" for k in (1, 2, 3, 4, "c") for axis in ("u", "v")]
    return dict(zip(names, px.ravel().tolist()))


def _truth(sc: Scenario, opts: Options) -> dict:
    doc = {"scenario": sc.name, "camera_in_base": matrix(sc.camera_in_base)}
    if sc.plate_in_effector is not None:
        doc["plate_in_effector"] = matrix(sc.plate_in_effector)
    poses = {}
    for pose in sc.poses:
        entry = {"plate_in_camera": matrix(pose.plate_in_camera), "plate_in_base": matrix(pose.plate_in_base)}
        if pose.effector_in_base is not None:
            entry["effector_in_base"] = matrix(pose.effector_in_base)
            entry["q_true"] = [round(float(q), 12) for q in pose.q_true_rad]
        if pose.upside_down:
            entry["upside_down"] = True
        poses[pose.pose] = entry
    doc["poses"] = poses
    doc["noise"] = opts.record(sc.name)
    return doc


def _session_yaml(sc: Scenario, scenario: str, seed: int, opts: Options) -> dict:
    cam = sc.camera
    doc = {
        "format": FORMAT,
        "kind": sc.kind,
        "description": f"simulated '{scenario}' session (spotcal.sim, seed {seed}); ground truth in truth.yaml",
        "camera": camera_block(cam),
        "plate": {
            "side": sc.plate.side_m,
            "in_effector": matrix(sc.plate.in_effector),
            "in_effector_known": sc.plate.in_effector_known,
        },
    }
    if sc.kind == "calibration":
        doc["robot"] = {"urdf": URDF, "frame": "effector"}
    doc.update(sc.extra)
    doc["simulation"] = {"scenario": scenario, "seed": seed, "options": opts.record(scenario)}
    return doc
