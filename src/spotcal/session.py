"""The session format ``spotcal-session/1`` and its one loader (docs/session-format.md).

Every problem found is raised as `SessionError` naming the file and, where
there is one, the row, so that callers can report it without a traceback.
"""

from __future__ import annotations

import logging
import math
import re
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
STATIC_COLUMNS = ["height", "tilt", "gx", "gy", "gz"]  # what is known of a static session's plate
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
    calibration: str | None = None  # static sessions: the calibration session that maps them to base

    def frame_path(self, row: int) -> Path:
        return self.folder / str(self.frames["file"].iloc[row])

    @property
    def poses(self) -> list[int]:
        return sorted(self.frames["pose"].unique().tolist())


NAME_PATTERN = re.compile(r"[A-Za-z0-9_-]+")


def check_session_name(name: str, path=None) -> str:
    """``name`` if it is a valid session name (letters, digits, ``_``, ``-``), else `SessionError`.

    Names become folder names under results/ and Snakemake wildcards, so nothing else is allowed:
    no path separators, no ``..``, nothing a shell would interpret.
    """
    if not NAME_PATTERN.fullmatch(str(name)):
        raise SessionError(path or name, f"session name {str(name)!r} may only contain letters, digits, '_' and '-'")
    return str(name)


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
    except IsADirectoryError:
        raise SessionError(path, "is a folder, expected a file") from None
    except (ValueError, OverflowError, RecursionError) as exc:  # e.g. a date like 2009-13-45
        raise SessionError(path, f"not valid YAML ({exc})") from None
    except OSError as exc:
        raise SessionError(path, f"cannot read ({exc.strerror})") from None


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
        if not np.isfinite(np.asarray(plate_spec["in_effector"], dtype=float)).all():
            raise SessionError(path, "plate/in_effector: not all entries are finite numbers")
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
    _check_settings(camera, detection, capture, path)
    return camera, plate, detection, capture


def _check_settings(camera: Camera, detection: Detection, capture: Capture, path: Path) -> None:
    numbers = {**{f"camera/{k}": v for k, v in vars(camera).items()}, "capture/max_error": capture.max_error}
    for name, value in numbers.items():
        if not np.isfinite(np.asarray(value, dtype=float)).all():
            raise SessionError(path, f"{name}: {value} is not a finite number")
    if capture.pic_count > capture.max_pic:
        raise SessionError(path, f"capture: pic_count {capture.pic_count} > max_pic {capture.max_pic}: no pose could ever finish")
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
    except OSError as exc:
        raise SessionError(path, f"cannot read ({exc.strerror})") from None
    missing = [c for c in BASE_COLUMNS if c not in table.columns]
    if missing:
        raise SessionError(path, f"missing column(s) {', '.join(missing)}; header is {', '.join(table.columns)}")
    if table.empty:
        raise SessionError(path, "no frames listed")
    return table


def _shown(value) -> str:
    """A cell as the user wrote it: pandas has already turned both '' and 'nan' into NaN."""
    if isinstance(value, str):
        return repr(value)
    return "empty or NaN" if pd.isna(value) else str(value)


def _check_rows(table: pd.DataFrame, path: Path, numeric: list[str]) -> None:
    for col in ["frame", "pose", *numeric]:
        values = pd.to_numeric(table[col], errors="coerce")
        bad = ~np.isfinite(values.to_numpy(dtype=float))
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise SessionError(path, f"column '{col}' is {_shown(table[col].iloc[row])}, not a finite number", row + 1)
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
        if "\0" in name:
            raise SessionError(path, "file name contains a NUL character", i + 1)
        target = (folder / name).resolve()
        if root not in target.parents:
            raise SessionError(path, f"file '{name}' lies outside the session folder", i + 1)


def joint_columns(columns) -> list[str]:
    """The ``q1..qN`` joint-angle columns, in joint order."""
    return sorted((c for c in columns if c.startswith("q") and c[1:].isdigit()), key=lambda c: int(c[1:]))


def _pose_columns(table: pd.DataFrame, path: Path) -> list[str]:
    """The numeric columns that give the arm pose; all seven of x..qw or none of them."""
    partial = [c for c in POSE_COLUMNS if c in table.columns]
    if partial and len(partial) < len(POSE_COLUMNS):
        missing = [c for c in POSE_COLUMNS if c not in table.columns]
        raise SessionError(path, f"pose columns {', '.join(partial)} without {', '.join(missing)}")
    return partial + joint_columns(table.columns)


def _effector_poses(table: pd.DataFrame, path: Path, robot: RobotRef | None, folder: Path) -> list[Transform] | None:
    joints = joint_columns(table.columns)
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
    check_session_name(folder.absolute().name, folder)
    yaml_path = folder / "session.yaml"
    doc = validate_session_yaml(read_yaml(yaml_path), yaml_path)
    legacy = _legacy_settings(folder)
    camera, plate, detection, capture = _settings(doc, yaml_path, legacy)
    robot = RobotRef(**doc["robot"]) if "robot" in doc else None
    poses_path = folder / "poses.csv"
    table = _read_table(poses_path)
    kind = doc.get("kind", "calibration")
    known_cols = [c for c in STATIC_COLUMNS if c in table.columns]
    _check_rows(table, poses_path, _pose_columns(table, poses_path) + known_cols)
    _check_files(table, folder, poses_path)
    effector = _effector_poses(table, poses_path, robot, folder)
    if kind == "calibration" and effector is None:
        raise SessionError(poses_path, "a calibration session needs x,y,z,qx,qy,qz,qw or q1..qN columns")
    return Session(folder.absolute().name, folder, kind, camera, plate, detection, capture, robot, table, effector,
                   doc.get("calibration"))


def _legacy_settings(folder: Path) -> dict:
    """Settings from a FraDIA ``spots.cfg`` beside session.yaml (session.yaml wins on conflicts)."""
    cfg = folder / "spots.cfg"
    if not cfg.exists():
        return {}
    from .legacy import read_legacy_config

    return read_legacy_config(cfg)


def discover_sessions(raw_dir) -> list[str]:
    """Names of all folders under ``raw_dir`` that hold a session.yaml, sorted.

    A folder whose name is not a valid session name is left out with a warning naming it.
    """
    names = []
    for path in sorted(Path(raw_dir).glob("*/session.yaml")):
        try:
            names.append(check_session_name(path.parent.name, path.parent))
        except SessionError as exc:
            logging.getLogger(__name__).warning("skipped: %s", exc)
    return names


# Last bytes of a complete file: PNG's IEND chunk, JPEG's end-of-image marker.
_PNG_END = b"\x00\x00\x00\x00IEND\xaeB`\x82"
_JPEG_END = b"\xff\xd9"
FRAME_COLUMNS = ["row", "frame", "file", "status", "message"]


def frame_problem(path, camera: Camera) -> tuple[str, str] | None:
    """``(status, message)`` for an image that cannot be used, or None; cheap: no full decode.

    Reads the header (format, size, colour mode) and the last bytes (truncation). Status is
    ``unreadable`` or ``wrong_size`` as in frames.csv (docs/outputs.md). Damage inside the
    compressed data is only found by decoding, which the detection stage does anyway.
    """
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    try:
        with Image.open(path) as image:
            fmt, size, mode = image.format, image.size, image.mode
        with open(path, "rb") as fh:
            fh.seek(max(path.stat().st_size - 64, 0))
            tail = fh.read().rstrip(b"\x00")
    except FileNotFoundError:
        return "unreadable", "image file not found"
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
        return "unreadable", f"not a readable PNG or JPEG image ({type(exc).__name__})"
    if fmt not in ("PNG", "JPEG"):
        return "unreadable", f"{fmt} image; frames must be PNG or JPEG"
    if not tail.endswith(_PNG_END if fmt == "PNG" else _JPEG_END):
        return "unreadable", f"truncated {fmt} file (no end marker)"
    if mode not in ("RGB", "RGBA", "P"):
        return "unreadable", f"not an 8-bit colour image (mode {mode})"
    if size != (camera.width, camera.height):
        return "wrong_size", f"image is {size[0]}x{size[1]}, session.yaml camera is {camera.width}x{camera.height}"
    return None


def check_frames(session: Session) -> pd.DataFrame:
    """One row per unusable frame: ``row`` (of poses.csv, from 1), ``frame, file, status, message``."""
    rows = []
    for i, (frame, name) in enumerate(zip(session.frames["frame"], session.frames["file"])):
        found = frame_problem(session.folder / str(name), session.camera)
        if found is not None:
            rows.append([i + 1, int(frame), str(name), *found])
    return pd.DataFrame(rows, columns=FRAME_COLUMNS)


def session_document(session: Session) -> dict:
    """The session.yaml mapping that `load_session` reads back as ``session``'s settings."""
    cam, plate, det, cap = session.camera, session.plate, session.detection, session.capture
    doc = {
        "format": FORMAT,
        "kind": session.kind,
        "camera": {**vars(cam), "dist": list(cam.dist)},
        "plate": {"side": plate.side_m, "in_effector": plate.in_effector.matrix.tolist(), "in_effector_known": plate.in_effector_known},
        "detection": {
            **{c: {k: list(getattr(getattr(det, c), k)) for k in "hsv"} for c in ("green", "red")},
            **{k: getattr(det, k) for k in ("min_size", "max_size", "max_count")},
        },
        "capture": vars(cap).copy(),
    }
    if session.robot is not None:
        doc["robot"] = vars(session.robot).copy()
    if session.calibration is not None:
        doc["calibration"] = session.calibration
    return doc


def write_session(folder, session: Session) -> Path:
    """Write ``session`` as session.yaml + poses.csv in ``folder`` (images are the caller's)."""
    from .io import write_csv, write_yaml

    folder = Path(folder)
    write_yaml(folder / "session.yaml", session_document(session))
    table = session.frames.copy()
    if session.effector_in_base is not None and not joint_columns(table.columns):
        poses = np.array([np.r_[t.translation_m, t.quat_xyzw] for t in session.effector_in_base])
        for j, col in enumerate(POSE_COLUMNS):
            table[col] = poses[:, j]
    write_csv(folder / "poses.csv", table)
    return folder
