"""The next poses for a session: its poses so far, the current camera_in_base, the next poses.

Inputs, each from the best source there is (the table printed and docs/planning.md say which):

* camera_in_base (and plate_in_effector when it was estimated): ``calibration.json`` of the
  session's results if present, else a rough ``in_base`` in the ``--camera`` file, else, for a
  session the simulator wrote, the simulated lab's rig (thesis Table 2) as the prior guess;
* noise levels: the calibration's ML ``noise_model`` if present; else the frames' scatter from
  ``frames.csv`` for the detection and the simulator's repeatability (``session.yaml``
  ``simulation.options`` or its defaults) for the robot; else `DEFAULT_PIXEL_PX`;
* the robot: the session's URDF, or the one ``--robot`` names; frames per pose: ``capture.pic_count``;
* the camera's intrinsics: session.yaml's (or spots.cfg's) ``camera`` block, or the ``--camera`` file;
* any target but the plate: the arm error model the calibration chose (``arm_model``, a Cartesian
  one), its parameters estimated beside the sensor and weighed by the planner (`planned_arm`).

Nothing is guessed for a real rig: without a robot, a camera, or a camera_in_base to plan around,
planning is refused with what is missing and how to give it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from ..calibrate.arm import PLAIN, SIZES, ArmCorrection
from ..calibrate.observations import DOT_PX, first_effector_per_pose, pooled_scatter_px, read_frames
from ..calibrate.uncertainty import pose_information
from ..calibrate.weighting import NoiseModel
from ..core.camera import Camera
from ..core.errors import SessionError
from ..core.io import read_yaml
from ..core.lab import LAB_CAMERA_IN_BASE, REPEATABILITY_DEG, REPEATABILITY_M
from ..core.robot import BUILTIN_URDFS, load_robot, urdf_path
from ..core.transforms import Transform
from ..session.controller import PoseFormat, recorded_format, written
from ..session.format2 import CAMERA_KEYS
from ..session.legacy import read_legacy_config
from ..session.limits import optional_session_file
from ..session.model import Session, joint_columns
from ..session.targets import MOUNT_NAME, SENSOR_NAME
from . import candidates as C
from . import general as G
from .information import prior_information, simulator_noise
from .planner import MIN_CALIBRATION_POSES, Target, first_enough, greedy, sigma_curve

DEFAULT_PIXEL_PX = 0.5  # per frame: a real PAL camera's dot jitter; the simulator's is far smaller
MAX_PLANNED = 20  # poses proposed when no count is given and the target is never met


@dataclass(frozen=True)
class Plan:
    cell: C.Cell | G.Scene
    session_effector_in_base: np.ndarray  # (N, 4, 4), pose order
    planned: list[C.Candidate]
    curve: pd.DataFrame  # predicted 1σ after each pose, session poses first
    enough_at: int | None
    noise: NoiseModel
    sources: dict  # where camera_in_base and the noise levels came from


def _matrix(value, path: Path, key: str, child: str, parent: str) -> Transform:
    try:
        return Transform.from_matrix(value, child, parent)
    except (ValueError, TypeError) as exc:
        raise SessionError(path, f"{key}: {exc}") from None


def read_calibration(path: Path) -> dict | None:
    """calibration.json as a dict, None when absent; a broken file is a `SessionError`."""
    if not path.is_file():
        return None
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise SessionError(path, f"not valid JSON ({exc})") from None
    if not isinstance(doc, dict) or "camera_in_base" not in doc:
        raise SessionError(path, "expected a mapping with 'camera_in_base'")
    return doc


@dataclass(frozen=True)
class Rig:
    """What the command line gives where the session does not say: ``robot`` (a URDF path or a
    built-in name) and its ``frame``; ``camera``: a YAML file with the camera block (and optionally
    ``in_base``, a rough camera_in_base, 4x4 in metres); for a target other than the plate, how far
    candidates may go beyond what the session shows (`general.scene_of`): ``hull_margin_m`` outside
    the recorded positions' hull (Cartesian readings), ``depth_margin`` (a fraction) beyond the
    depths seen."""

    robot: str | None = None
    frame: str | None = None
    camera: Path | None = None
    hull_margin_m: float = G.HULL_MARGIN_M
    depth_margin: float = G.DEPTH_MARGIN


def _session_doc(session: Session) -> dict:
    return read_yaml(session.folder / "session.yaml") or {}


def _camera_file(path: Path) -> dict:
    """The ``--camera`` file: the camera block at the top level or under ``camera`` (a session.yaml,
    camera.json of the intrinsics stage), with ``in_base`` beside it if given."""
    doc = read_yaml(path)
    if not isinstance(doc, dict):
        raise SessionError(path, f"expected a mapping with {', '.join(CAMERA_KEYS)} (and optionally in_base)")
    block = doc["camera"] if isinstance(doc.get("camera"), dict) else doc
    return {**block, **({"in_base": doc["in_base"]} if "in_base" in doc else {})}


def _stated_camera(session: Session) -> dict:
    """The camera keys session.yaml and a spots.cfg beside it state (the loader fills the rest in)."""
    cfg = optional_session_file(session.folder, "spots.cfg")
    legacy = read_legacy_config(cfg).get("camera", {}) if cfg else {}
    return {**legacy, **(_session_doc(session).get("camera") or {})}


def _camera(session: Session, rig: Rig) -> Camera:
    if rig.camera is not None:
        spec = _camera_file(rig.camera)
        missing = [k for k in CAMERA_KEYS if k not in spec]
        if missing:
            raise SessionError(rig.camera, f"camera: missing {', '.join(missing)}")
        try:
            return Camera(**{k: tuple(spec[k]) if k == "dist" else spec[k] for k in CAMERA_KEYS})
        except (TypeError, ValueError) as exc:
            raise SessionError(rig.camera, f"camera: {exc}") from None
    stated = _stated_camera(session)
    missing = [k for k in CAMERA_KEYS if k not in stated]
    if missing:
        raise SessionError(
            session.folder / "session.yaml",
            f"camera: planning needs the camera's intrinsics, and session.yaml does not state {', '.join(missing)}; "
            "add them to its camera block, or give --camera FILE (a YAML with width, height, fx, fy, cx, cy, dist)",
        )
    return session.camera


def _shown(path: Path) -> str:
    """A results file as the report names it: session/file, never the machine's folders (issue 16)."""
    return f"{path.parent.name}/{path.name}"


def _camera_and_plate(
    session: Session, calibration: dict | None, path: Path, rig: Rig
) -> tuple[Transform, C.Plate, str]:
    if calibration is None:
        camera_in_base, source = _prior(session, rig, path)
        return camera_in_base, session.plate, source
    camera_in_base = _matrix(calibration["camera_in_base"], path, "camera_in_base", "camera", "base")
    plate = session.plate
    if calibration.get("target_mount_estimated") and "plate_in_effector" in calibration:
        plate = replace(
            plate, in_effector=_matrix(calibration["plate_in_effector"], path, "plate_in_effector", "plate", "effector")
        )
    return camera_in_base, plate, _shown(path)


def _prior(session: Session, rig: Rig, calibration_json: Path) -> tuple[Transform, str]:
    """A rough camera_in_base before any calibration, and where it came from: the user's, or the
    lab's for a session simulated in it."""
    if rig.camera is not None and "in_base" in (spec := _camera_file(rig.camera)):
        return _matrix(spec["in_base"], rig.camera, "in_base", "camera", "base"), f"prior: in_base of {rig.camera}"
    if "simulation" in _session_doc(session):
        return LAB_CAMERA_IN_BASE, "prior: the simulated lab's rig (thesis Table 2)"
    raise SessionError(
        calibration_json,
        "no camera_in_base to plan around: calibrate the poses taken so far first (spotcal calibrate), "
        "or give a rough in_base (camera_in_base, 4x4 in metres) in the --camera file",
    )


def _robot_noise(session: Session) -> tuple[float, float]:
    """The robot's reporting noise (metres, degrees) the simulator recorded in session.yaml
    (``simulation.options``; the simulated lab's for a real session)."""
    recorded = (_session_doc(session).get("simulation") or {}).get("options") or {}
    try:
        return float(recorded.get("repeatability_m", REPEATABILITY_M)), float(
            recorded.get("repeatability_deg", REPEATABILITY_DEG)
        )
    except (TypeError, ValueError):
        return REPEATABILITY_M, REPEATABILITY_DEG


def _noise(
    session: Session, calibration: dict | None, calibration_json: Path, frames_csv: Path | None
) -> tuple[NoiseModel, str]:
    model = ((calibration or {}).get("uncertainty") or {}).get("noise_model")
    if isinstance(model, dict) and all(k in model for k in NoiseModel.__dataclass_fields__):
        try:
            levels = {k: float(model[k]) for k in NoiseModel.__dataclass_fields__}
        except (TypeError, ValueError):
            raise SessionError(calibration_json, f"uncertainty/noise_model: {model} is not numbers") from None
        return NoiseModel(**levels), "calibration.json noise_model"
    pixel, source = DEFAULT_PIXEL_PX, f"default {DEFAULT_PIXEL_PX} px per frame"
    if frames_csv is not None and frames_csv.is_file():  # the four-dot plate's frames.csv: its dots' scatter
        frames = read_frames(frames_csv)
        scatter = (
            pooled_scatter_px(frames[DOT_PX].to_numpy(float), frames["pose"].to_numpy()) if len(frames) else np.nan
        )
        if np.isfinite(scatter):
            pixel, source = scatter, f"frame scatter in {_shown(frames_csv)}"
    return simulator_noise(pixel, 0.0, *_robot_noise(session)), f"detection {source}; robot: simulator repeatability"


def _robot(session: Session, rig: Rig):
    ref = session.robot
    if rig.robot is None and ref is None:
        raise SessionError(
            session.folder / "session.yaml",
            "robot: planning needs the arm's URDF, and session.yaml names none; add "
            "'robot: {urdf: <file>.urdf, frame: <the link poses.csv gives>}', or give --robot URDF "
            f"({' or '.join(f'--robot {name}' for name in BUILTIN_URDFS)} for the thesis's IRp-6)",
        )
    urdf = urdf_path(rig.robot, Path.cwd()) if rig.robot else urdf_path(ref.urdf, session.folder)
    where = "--robot" if rig.robot else session.folder / "session.yaml"
    if not urdf.is_file():
        raise SessionError(Path(str(where)), f"robot/urdf: {urdf} not found")
    frame = rig.frame or (ref.frame if ref else "effector")
    try:
        return load_robot(str(urdf), frame)
    except (ValueError, KeyError, RuntimeError) as exc:
        raise SessionError(Path(str(where)), f"robot: {urdf} frame {frame!r}: {exc}") from None


def plan_session(
    session: Session,
    calibration_json,
    frames_csv,
    count: int | None,
    target: Target,
    seed: int = 0,
    candidates: int = 150,
    criterion: str = "a",
    rig: Rig = Rig(),
) -> Plan:
    """The next poses for ``session`` (``count`` of them, or until ``target`` is met), from its
    calibration.json and frames.csv where they exist, and what ``rig`` gives where the session is silent."""
    calibration_json, frames_csv = Path(calibration_json), Path(frames_csv)
    if session.kind != "calibration":
        raise SessionError(session.folder / "session.yaml", "planning needs a calibration session (kind: calibration)")
    if session.effector_in_base is None:
        raise SessionError(
            session.folder / "poses.csv",
            "planning needs the arm's poses: the arm's URDF (session.yaml 'robot: {urdf: <file>.urdf, frame: <link>}' "
            "or --robot URDF) with joint angles q1..qN in poses.csv, or Cartesian effector readings "
            "(x, y, z, qx, qy, qz, qw) in poses.csv",
        )
    if session.target.type != "four_dots":
        return _plan_points(session, calibration_json, count, target, seed, candidates, criterion, rig)
    robot, camera = _robot(session, rig), _camera(session, rig)
    session = replace(session, camera=camera)
    calibration = read_calibration(calibration_json)
    camera_in_base, plate, camera_source = _camera_and_plate(session, calibration, calibration_json, rig)
    noise, noise_source = _noise(session, calibration, calibration_json, frames_csv)
    cell = C.Cell(robot, camera, plate, session.detection, camera_in_base)
    existing = np.stack(list(first_effector_per_pose(session).values()))
    frames = session.capture.pic_count
    estimate_plate = not plate.in_effector_known

    def information(effector):
        return pose_information(
            effector,
            frames,
            camera_in_base,
            plate.in_effector,
            session.camera,
            plate.dots_in_plate_m,
            noise,
            estimate_plate,
        )

    pool = C.sample_candidates(cell, candidates, np.random.default_rng(seed))
    if not pool:
        raise SessionError(
            session.folder / "session.yaml", "no reachable pose shows the plate usably; check camera and robot"
        )
    offer = information(C.effector_matrices(pool))
    sources = {"camera_in_base": camera_source, "noise": noise_source}
    return _plan(
        cell, existing, pool, information(existing), offer, estimate_plate, count, criterion, target, noise, sources
    )


def _chosen(
    prior, have, offer, count, criterion: str, target: Target, arm_weights=None
) -> tuple[list[int], pd.DataFrame]:
    """The candidates (indices into ``offer``) chosen after the session's poses (``have``): ``count``
    of them, or until the stopping rule; and the predicted-1σ curve over all poses."""
    chosen = greedy(prior + have.sum(axis=0), offer, count or MAX_PLANNED, criterion, target, arm_weights)
    if count is None:
        curve = sigma_curve(prior, np.concatenate([have, offer[chosen]]))
        enough = first_enough(curve, target, MIN_CALIBRATION_POSES)
        chosen = chosen[: max(enough - len(have), 0)] if enough is not None else chosen
    return chosen, sigma_curve(prior, np.concatenate([have, offer[chosen]]))


def _plan(
    place, existing, pool, have, offer, estimate_mount: bool, count, criterion, target, noise, sources, arm_weights=None
) -> Plan:
    """The plan of ``pool``'s candidates (their information ``offer``) after the session's poses
    (``have``), from the prior of the sensor (and the mount where it is estimated)."""
    chosen, curve = _chosen(prior_information(offer.shape[-1]), have, offer, count, criterion, target, arm_weights)
    enough = first_enough(curve, target, MIN_CALIBRATION_POSES)
    return Plan(place, existing, [pool[i] for i in chosen], curve, enough, noise, sources)


def _board_camera(session: Session, calibration_json: Path, rig: Rig) -> Camera:
    """The camera of a board session: the --camera file's, session.yaml's, else the intrinsics
    stage's camera.json beside calibration.json."""
    if rig.camera is None and session.camera is None:
        estimated = calibration_json.parent / "camera.json"
        if not estimated.is_file():
            raise SessionError(
                estimated, "planning needs the camera's intrinsics: run the intrinsics stage, or give --camera FILE"
            )
        rig = replace(rig, camera=estimated)
    return _camera(session, rig) if rig.camera is not None else session.camera


def _plan_points(session, calibration_json: Path, count, target: Target, seed, candidates, criterion, rig) -> Plan:
    """`plan_session` for any target other than the four-dot plate, either setup (`general`)."""
    calibration = read_calibration_points(calibration_json, session.setup)
    camera = _board_camera(session, calibration_json, rig)
    sensor_key, mount_key = SENSOR_NAME[session.setup], MOUNT_NAME[session.setup]
    sensor = np.asarray(calibration[sensor_key], float)
    mount = np.asarray(calibration.get(mount_key, session.target.mount.matrix), float)
    by_pose = first_effector_per_pose(session)
    existing = np.stack(list(by_pose.values()))
    method = calibration.get("method")
    used = ((calibration.get("methods") or {}).get(method) or {}).get("poses_used") or list(by_pose)
    accepted = np.stack([by_pose[p] for p in used if p in by_pose])
    robot = None if rig.robot is None and session.robot is None else _robot(session, rig)
    first = session.frames.groupby("pose", sort=True).head(1)
    joints = joint_columns(first.columns)
    recorded_q = first[joints].to_numpy(float) if robot is not None and joints else None
    scene = G.scene_of(
        session.setup,
        camera,
        sensor,
        mount,
        session.target.points_m,
        session.target.type,
        accepted,
        cartesian=recorded_q is None,
        depth_margin=rig.depth_margin,
        hull_margin_m=rig.hull_margin_m,
    )
    noise, noise_source = _noise(session, calibration, calibration_json, None)
    estimate_mount = bool(calibration.get("target_mount_estimated", not session.target.mount_known))
    frames = session.capture.pic_count

    arm, arm_source = planned_arm(calibration)

    def information(effector):
        return G.information(scene, effector, frames, noise, estimate_mount, arm)

    pool = G.sample(scene, existing, candidates, np.random.default_rng(seed), robot, recorded_q)
    if not pool:
        raise SessionError(
            calibration_json, "no candidate pose between the recorded ones shows the target usably: record more poses"
        )
    offer = information(np.stack([c.effector_in_base.matrix for c in pool]))
    reach = "URDF joint limits" if recorded_q is not None else "the recorded poses' hull"
    sources = {
        "camera_in_base": f"{_shown(calibration_json)} (reach: {reach})",
        "noise": noise_source,
        "arm_model": arm_source,
    }
    have = information(existing)
    return _plan(
        scene,
        existing,
        pool,
        have,
        offer,
        estimate_mount,
        count,
        criterion,
        target,
        noise,
        {**sources, "sensor": sensor_key},
        None if arm is None else G.arm_weights(arm, existing, target),
    )


def planned_arm(calibration: dict) -> tuple[ArmCorrection | None, str]:
    """The arm error model the calibration chose (its ``arm_model``), as the planner's information
    takes it, and what the report says of it. On the real sessions a plan blind to a chosen model
    left its parameters undetermined (docs/planning.md); joint offsets need the URDF's joint
    Jacobians, which the planner's candidates do not carry, so they are not planned with."""
    model = calibration.get("arm_model") or {}
    name = model.get("name", PLAIN)
    if name == PLAIN:
        return None, "none (the readings as reported)"
    if name not in SIZES:
        return None, f"{name} chosen by the calibration, not planned with (Cartesian models only)"
    return ArmCorrection.from_parameters(name, model.get("parameters") or {}), f"{name}, fitted beside the sensor"


def read_calibration_points(path: Path, setup: str) -> dict:
    """calibration.json of a session of any target: must exist and hold the setup's sensor pose."""
    if not path.is_file():
        raise SessionError(path, "planning for this target needs its calibration first: run spotcal calibrate")
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise SessionError(path, f"not valid JSON ({exc})") from None
    if not isinstance(doc, dict) or SENSOR_NAME[setup] not in doc:
        raise SessionError(path, f"expected a mapping with {SENSOR_NAME[setup]!r}")
    return doc


def _pose_columns(effector_in_base: Transform, fmt: PoseFormat | None) -> dict:
    """effector_in_base in metres and a quaternion (xyzw), and as the session's controller writes it
    where its import said how (`session.controller.written`)."""
    x, y, z = effector_in_base.translation_m
    qx, qy, qz, qw = effector_in_base.quat_xyzw
    controller = {} if fmt is None else written(effector_in_base, fmt)
    return {"x": x, "y": y, "z": z, "qx": qx, "qy": qy, "qz": qz, "qw": qw, **controller}


def plan_table(plan: Plan, session: Session) -> pd.DataFrame:
    """plan.csv: one row per pose, the session's first (``source`` session), then the planned ones;
    joint angles (rad), effector_in_base (m, quaternion xyzw), the plate centre pixel predicted
    under the camera estimate, and the predicted 1σ of camera_in_base after that pose; for a session
    imported from a controller's pose file, the poses also in its units and rotation convention
    (``controller_*``, `session.controller.POSE_FORMAT`)."""
    fmt = recorded_format(session.folder)
    first = session.frames.groupby("pose", sort=True).head(1)
    joints = joint_columns(session.frames.columns)
    rows = []
    for (_, frame), matrix in zip(first.iterrows(), plan.session_effector_in_base):
        rows.append(
            {
                "source": "session",
                "pose": int(frame["pose"]),
                **{j: frame[j] for j in joints},
                **_pose_columns(Transform.from_matrix(matrix, "effector", "base"), fmt),
            }
        )
    next_pose = int(first["pose"].max()) + 1
    for k, c in enumerate(plan.planned):
        rows.append(
            {
                "source": "plan",
                "pose": next_pose + k,
                **{f"q{j + 1}": q for j, q in enumerate(() if c.q_rad is None else c.q_rad)},
                **_pose_columns(c.effector_in_base, fmt),
                "u_px": c.centre_px[0],
                "v_px": c.centre_px[1],
                "depth_m": c.depth_m,
            }
        )
    table = pd.DataFrame(rows)
    curve = plan.curve.drop(columns="poses")
    table = pd.concat([plan.curve[["poses"]], table, curve.add_prefix("sigma_")], axis=1)
    table["enough"] = [int(plan.enough_at is not None and k >= plan.enough_at) for k in plan.curve["poses"]]
    return table
