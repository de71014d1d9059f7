"""The session format ``spotcal-session/1`` and its one loader (docs/session-format.md).

Every problem found is raised as `SessionError` naming the file and, where
there is one, the row, so that callers can report it without a traceback.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path

import jsonschema
import numpy as np
import pandas as pd
import yaml

from .transforms import Transform

FORMAT = "spotcal-session/1"
POSE_COLUMNS = ["x", "y", "z", "qx", "qy", "qz", "qw"]
BASE_COLUMNS = ["frame", "pose", "file"]
QUATERNION_TOLERANCE = 1e-3  # |q| further than this from 1 is a corrupt row, not rounding


class SessionError(ValueError):
    """A problem in a session's files, with the file and (optionally) the 1-based data row."""

    def __init__(self, path, message: str, row: int | None = None):
        self.path, self.row, self.message = Path(path), row, message
        where = f"{self.path}" + (f", row {row}" if row is not None else "")
        super().__init__(f"{where}: {message}")


@dataclass(frozen=True)
class Camera:
    """Pinhole intrinsics in pixels; ``dist`` in OpenCV order k1, k2, p1, p2, k3."""

    width: int = 768
    height: int = 576
    fx: float = 1090.50896
    fy: float = 1128.92073
    cx: float = 416.23124
    cy: float = 207.41472
    dist: tuple[float, ...] = (-0.12960, 0.35864, -0.02006, -0.01716, 0.0)

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])

    @property
    def dist_coeffs(self) -> np.ndarray:
        return np.asarray(self.dist, dtype=float)


# Thesis §2.1.3: h = 0.002 m (half thickness, rounded), d = 0.097 m.
_S = math.sqrt(0.5)
THESIS_PLATE_IN_EFFECTOR = np.array(
    [[0, 0, 1, 0.002], [-_S, _S, 0, 0], [-_S, -_S, 0, 0.097], [0, 0, 0, 1.0]]
)


@dataclass(frozen=True)
class Plate:
    """The four-dot plate: spacing ``side_m`` (a) and its pose in the effector frame."""

    side_m: float = 0.07
    in_effector: Transform = field(
        default_factory=lambda: Transform.from_matrix(THESIS_PLATE_IN_EFFECTOR, "plate", "effector")
    )
    in_effector_known: bool = True

    @property
    def dots_in_plate_m(self) -> np.ndarray:
        """Dots 1..4 in the plate frame (thesis Fig. 7): dot 1 (red) on +x, counter-clockwise."""
        r = self.side_m * math.sqrt(2) / 2
        return np.array([[r, 0, 0], [0, r, 0], [-r, 0, 0], [0, -r, 0]])


@dataclass(frozen=True)
class HSVBox:
    """Pass band per channel; hue in degrees [0, 360), a hue range with min > max wraps through 0."""

    h: tuple[float, float]
    s: tuple[float, float]
    v: tuple[float, float]


@dataclass(frozen=True)
class Detection:
    """Thesis Table 3 defaults; the legacy red box 20..350 is written here as the band 350..20."""

    green: HSVBox = HSVBox((70, 112), (50, 210), (80, 220))
    red: HSVBox = HSVBox((350, 20), (110, 230), (90, 170))
    min_size: int = 35
    max_size: int = 2000
    max_count: int = 100


@dataclass(frozen=True)
class Capture:
    """Per-pose rule of §4.2: good frames per pose, max minimisation error, frames before giving up."""

    pic_count: int = 10
    max_error: float = 3.9
    max_pic: int = 100


@dataclass(frozen=True)
class RobotRef:
    urdf: str
    frame: str = "effector"


@dataclass
class Session:
    """A loaded, validated session. ``frames`` has one row per frame, in file order."""

    name: str
    folder: Path
    kind: str
    camera: Camera
    plate: Plate
    detection: Detection
    capture: Capture
    robot: RobotRef | None
    frames: pd.DataFrame
    effector_in_base: list[Transform] | None = None  # one per row of ``frames``; None for static

    def frame_path(self, row: int) -> Path:
        return self.folder / str(self.frames["file"].iloc[row])

    @property
    def poses(self) -> list[int]:
        return sorted(self.frames["pose"].unique().tolist())


def _schema() -> dict:
    text = (resources.files("spotcal") / "schemas" / "session.schema.yaml").read_text()
    return yaml.safe_load(text)


def read_yaml(path: Path):
    """Safe YAML load with the file named in any error."""
    try:
        with open(path, encoding="utf-8") as fh:
            return yaml.safe_load(fh)
    except FileNotFoundError:
        raise SessionError(path, "file not found") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        row = mark.line + 1 if mark is not None else None
        raise SessionError(path, f"not valid YAML ({getattr(exc, 'problem', exc)})", row) from None
    except UnicodeDecodeError:
        raise SessionError(path, "not a UTF-8 text file") from None


def validate_session_yaml(doc, path: Path) -> dict:
    if not isinstance(doc, dict):
        raise SessionError(path, "expected a mapping with at least 'format: spotcal-session/1'")
    fmt = doc.get("format")
    if fmt != FORMAT:
        raise SessionError(path, f"unknown format {fmt!r}; this version reads '{FORMAT}'")
    errors = sorted(jsonschema.Draft202012Validator(_schema()).iter_errors(doc), key=lambda e: list(e.path))
    if errors:
        err = errors[0]
        where = "/".join(str(p) for p in err.path) or "(top level)"
        raise SessionError(path, f"{where}: {err.message}")
    return doc


def _hsv_box(spec: dict | None, default: HSVBox) -> HSVBox:
    spec = spec or {}
    return HSVBox(*(tuple(spec.get(k, getattr(default, k))) for k in ("h", "s", "v")))


def _settings(doc: dict, path: Path, legacy: dict) -> tuple[Camera, Plate, Detection, Capture]:
    cam_spec = {**legacy.get("camera", {}), **doc.get("camera", {})}
    if "dist" in cam_spec:
        cam_spec["dist"] = tuple(cam_spec["dist"])
    camera = Camera(**cam_spec)
    plate_spec = {**legacy.get("plate", {}), **doc.get("plate", {})}
    plate = Plate()
    if "side" in plate_spec:
        plate = replace(plate, side_m=float(plate_spec["side"]))
    if "in_effector" in plate_spec:
        try:
            plate = replace(plate, in_effector=Transform.from_matrix(plate_spec["in_effector"], "plate", "effector"))
        except ValueError as exc:
            raise SessionError(path, f"plate/in_effector: {exc}") from None
    plate = replace(plate, in_effector_known=bool(plate_spec.get("in_effector_known", True)))
    det_spec = {**legacy.get("detection", {}), **doc.get("detection", {})}
    base = Detection()
    detection = Detection(
        green=_hsv_box(det_spec.get("green"), base.green),
        red=_hsv_box(det_spec.get("red"), base.red),
        **{k: det_spec[k] for k in ("min_size", "max_size", "max_count") if k in det_spec},
    )
    capture = Capture(**{**legacy.get("capture", {}), **doc.get("capture", {})})
    _check_settings(camera, detection, path)
    return camera, plate, detection, capture


def _check_settings(camera: Camera, detection: Detection, path: Path) -> None:
    if detection.min_size > detection.max_size:
        raise SessionError(path, f"detection: min_size {detection.min_size} > max_size {detection.max_size}")
    for colour in ("green", "red"):
        box = getattr(detection, colour)
        for channel, top in (("h", 360), ("s", 255), ("v", 255)):
            lo, hi = getattr(box, channel)
            if not (0 <= lo <= top and 0 <= hi <= top):
                raise SessionError(path, f"detection/{colour}/{channel}: {lo}..{hi} outside 0..{top}")
            if channel != "h" and lo > hi:
                raise SessionError(path, f"detection/{colour}/{channel}: min {lo} > max {hi} (only hue may wrap)")
    if not (0 <= camera.cx <= camera.width and 0 <= camera.cy <= camera.height):
        raise SessionError(path, "camera: principal point (cx, cy) lies outside the image")


def _read_table(path: Path) -> pd.DataFrame:
    try:
        table = pd.read_csv(path, comment=None, skipinitialspace=True)
    except FileNotFoundError:
        raise SessionError(path, "file not found") from None
    except pd.errors.EmptyDataError:
        raise SessionError(path, "empty file: expected a header 'frame,pose,file,...' and one row per frame") from None
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise SessionError(path, f"malformed CSV ({str(exc).strip()})") from None
    missing = [c for c in BASE_COLUMNS if c not in table.columns]
    if missing:
        raise SessionError(path, f"missing column(s) {', '.join(missing)}; header is {', '.join(table.columns)}")
    if table.empty:
        raise SessionError(path, "no frames listed")
    return table


def _check_rows(table: pd.DataFrame, path: Path, numeric: list[str]) -> None:
    for col in ["frame", "pose", *numeric]:
        values = pd.to_numeric(table[col], errors="coerce")
        bad = ~np.isfinite(values.to_numpy(dtype=float))
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise SessionError(path, f"column '{col}' is {table[col].iloc[row]!r}, not a finite number", row + 1)
        table[col] = values
    for col in ("frame", "pose"):
        frac = table[col] != np.round(table[col])
        if frac.any():
            row = int(np.flatnonzero(frac)[0])
            raise SessionError(path, f"column '{col}' must be a whole number, got {table[col].iloc[row]}", row + 1)
        table[col] = table[col].astype(int)
    dup = table["frame"].duplicated()
    if dup.any():
        row = int(np.flatnonzero(dup)[0])
        raise SessionError(path, f"duplicate frame id {table['frame'].iloc[row]}", row + 1)
    blank = table["file"].isna() | (table["file"].astype(str).str.strip() == "")
    if blank.any():
        raise SessionError(path, "empty 'file'", int(np.flatnonzero(blank)[0]) + 1)


def _check_files(table: pd.DataFrame, folder: Path, path: Path) -> None:
    root = folder.resolve()
    for i, name in enumerate(table["file"].astype(str)):
        target = (folder / name).resolve()
        if root not in target.parents:
            raise SessionError(path, f"file '{name}' lies outside the session folder", i + 1)


def _effector_poses(table: pd.DataFrame, path: Path, robot: RobotRef | None, folder: Path) -> list[Transform] | None:
    joints = sorted((c for c in table.columns if c.startswith("q") and c[1:].isdigit()), key=lambda c: int(c[1:]))
    has_pose = all(c in table.columns for c in POSE_COLUMNS)
    if has_pose:
        quat = table[["qx", "qy", "qz", "qw"]].to_numpy(float)
        norm = np.linalg.norm(quat, axis=1)
        bad = np.abs(norm - 1) > QUATERNION_TOLERANCE
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise SessionError(path, f"quaternion (qx,qy,qz,qw) has norm {norm[row]:.6f}, not 1", row + 1)
        xyz = table[["x", "y", "z"]].to_numpy(float)
        return [Transform.from_xyz_quat(p, q / np.linalg.norm(q), "effector", "base") for p, q in zip(xyz, quat)]
    if joints:
        if robot is None:
            raise SessionError(path, f"joint columns {', '.join(joints)} but session.yaml has no 'robot: {{urdf: ...}}'")
        return _forward_kinematics(table, joints, path, robot, folder)
    return None


def _forward_kinematics(table, joints, path, robot_ref: RobotRef, folder: Path) -> list[Transform]:
    from .robot import load_robot, urdf_path

    urdf = urdf_path(robot_ref.urdf, folder)
    if not urdf.is_file():
        raise SessionError(folder / "session.yaml", f"robot/urdf: {urdf} not found")
    try:
        robot = load_robot(str(urdf), robot_ref.frame)
    except (ValueError, RuntimeError) as exc:
        raise SessionError(urdf, f"cannot build the robot model ({exc})") from None
    if len(joints) != robot.dof:
        raise SessionError(path, f"{len(joints)} joint columns but {urdf.name} has {robot.dof} joints")
    q = table[joints].to_numpy(float)
    return [robot.effector_in_base(row) for row in q]


def load_session(folder) -> Session:
    """Read and validate ``folder/session.yaml`` and ``folder/poses.csv``."""
    folder = Path(folder)
    yaml_path = folder / "session.yaml"
    doc = validate_session_yaml(read_yaml(yaml_path), yaml_path)
    legacy = _legacy_settings(folder)
    camera, plate, detection, capture = _settings(doc, yaml_path, legacy)
    robot = RobotRef(**doc["robot"]) if "robot" in doc else None
    poses_path = folder / "poses.csv"
    table = _read_table(poses_path)
    kind = doc.get("kind", "calibration")
    pose_cols = [c for c in table.columns if c in POSE_COLUMNS or (c.startswith("q") and c[1:].isdigit())]
    _check_rows(table, poses_path, pose_cols)
    _check_files(table, folder, poses_path)
    effector = _effector_poses(table, poses_path, robot, folder)
    if kind == "calibration" and effector is None:
        raise SessionError(poses_path, "a calibration session needs x,y,z,qx,qy,qz,qw or q1..qN columns")
    return Session(folder.name, folder, kind, camera, plate, detection, capture, robot, table, effector)


def _legacy_settings(folder: Path) -> dict:
    """Settings from a FraDIA ``spots.cfg`` beside session.yaml (session.yaml wins on conflicts)."""
    cfg = folder / "spots.cfg"
    if not cfg.exists():
        return {}
    from .legacy import read_legacy_config

    return read_legacy_config(cfg)


def discover_sessions(raw_dir) -> list[str]:
    """Names of all folders under ``raw_dir`` that hold a session.yaml, sorted."""
    raw = Path(raw_dir)
    return sorted(p.parent.name for p in raw.glob("*/session.yaml"))
