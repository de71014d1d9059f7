"""Ground truth of a session (truth.yaml with truth_dots.csv, or for a board session
truth_points.csv; docs/session-format.md): all of it for a simulated session; a captured one may
have only a measured ``camera_in_base`` in truth.yaml (say from a laser tracker), and
truth_dots.csv only where the dots were measured too.

Only accuracy pages and tests read this; the analysis never does.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ..core.camera import Camera
from ..core.errors import SessionError
from ..core.io import check_regular_file, read_yaml
from ..core.tables import read_csv_checked
from ..core.transforms import Transform
from .limits import MAX_TRUTH_BYTES, MAX_TRUTH_VALUES, optional_session_file, session_file

DOT_COLUMNS = (
    ["frame"] + [f"{a}{k}" for k in (1, 2, 3, 4, "c") for a in ("u", "v")] + [f"visible{k}" for k in range(1, 5)]
)


@dataclass(frozen=True)
class PoseTruth:
    """True poses at one pose id; ``effector_in_base`` only for calibration sessions.

    ``upside_down``: the plate sits half a turn about its normal from how it is mounted
    (plate_in_base = effector_in_base @ plate_in_effector @ Rz(180 deg)).
    """

    plate_in_camera: Transform
    plate_in_base: Transform | None
    effector_in_base: Transform | None
    upside_down: bool = False


@dataclass(frozen=True)
class Truth:
    camera_in_base: Transform | None
    plate_in_effector: Transform | None  # the true one; session.yaml may state a perturbed one
    poses: dict[int, PoseTruth]
    noise: dict  # the simulator's settings
    dots: pd.DataFrame | None  # truth_dots.csv, where there is one: distorted pixels of the dots and centre per frame


def _transform(doc: dict, key: str, child: str, parent: str, path: Path, where: str = "") -> Transform | None:
    if key not in doc:
        return None
    try:
        return Transform.from_matrix(doc[key], child, parent)
    except (ValueError, TypeError) as exc:
        raise SessionError(path, f"{where}{key}: {exc}") from None


def _poses(doc: dict, path: Path) -> dict[int, PoseTruth]:
    poses = doc.get("poses") or {}
    if not isinstance(poses, dict) or not all(isinstance(p, int) for p in poses):
        raise SessionError(path, "'poses' must map each pose id (a whole number) to its true transforms")
    out = {}
    for pose_id, entry in poses.items():
        where = f"poses/{pose_id}/"
        if not isinstance(entry, dict) or "plate_in_camera" not in entry:
            raise SessionError(path, f"{where}: needs at least plate_in_camera")
        out[int(pose_id)] = PoseTruth(
            _transform(entry, "plate_in_camera", "plate", "camera", path, where),
            _transform(entry, "plate_in_base", "plate", "base", path, where),
            _transform(entry, "effector_in_base", "effector", "base", path, where),
            bool(entry.get("upside_down", False)),
        )
    return out


def load_truth(folder) -> Truth:
    """Read ``folder/truth.yaml``, and ``folder/truth_dots.csv`` where there is one."""
    folder = Path(folder)
    path = session_file(folder, "truth.yaml")
    doc = read_yaml(path, MAX_TRUTH_BYTES, MAX_TRUTH_VALUES)
    if not isinstance(doc, dict):
        raise SessionError(path, "expected a mapping with camera_in_base, poses, ...")
    dots_csv = optional_session_file(folder, "truth_dots.csv")
    if dots_csv is not None:
        check_regular_file(dots_csv, MAX_TRUTH_BYTES)
    return Truth(
        camera_in_base=_transform(doc, "camera_in_base", "camera", "base", path),
        plate_in_effector=_transform(doc, "plate_in_effector", "plate", "effector", path),
        poses=_poses(doc, path),
        noise=dict(doc.get("noise") or {}),
        dots=None if dots_csv is None else read_csv_checked(dots_csv, DOT_COLUMNS),
    )


POINT_COLUMNS = ["frame", "point", "u", "v", "visible"]


@dataclass(frozen=True)
class TargetPoseTruth:
    """True poses at one pose id of a board session."""

    target_in_camera: Transform
    effector_in_base: Transform


@dataclass(frozen=True)
class TargetTruth:
    """Ground truth of a simulated spotcal-session/2 board session (truth.yaml, truth_points.csv).

    ``rig``: camera_in_base (eye-to-hand) or camera_in_effector (eye-in-hand); ``mount``:
    target_in_effector or target_in_base, the true one (session.yaml may state another).
    """

    setup: str
    camera: Camera
    rig: Transform
    mount: Transform
    poses: dict[int, TargetPoseTruth]
    noise: dict
    points: pd.DataFrame  # truth_points.csv: distorted pixels of every target point in every frame


RIG = {"eye_to_hand": ("camera_in_base", "camera", "base"), "eye_in_hand": ("camera_in_effector", "camera", "effector")}
MOUNT = {
    "eye_to_hand": ("target_in_effector", "target", "effector"),
    "eye_in_hand": ("target_in_base", "target", "base"),
}


def load_target_truth(folder) -> TargetTruth:
    """Read ``folder/truth.yaml`` and ``folder/truth_points.csv`` of a simulated board session."""
    folder = Path(folder)
    path = session_file(folder, "truth.yaml")
    doc = read_yaml(path, MAX_TRUTH_BYTES, MAX_TRUTH_VALUES)
    if not isinstance(doc, dict) or doc.get("setup") not in RIG:
        raise SessionError(path, "expected a board session's truth: setup, camera, the rig, the mount, poses")
    setup = doc["setup"]
    poses = {}
    for pose_id, entry in (doc.get("poses") or {}).items():
        where = f"poses/{pose_id}/"
        poses[int(pose_id)] = TargetPoseTruth(
            _transform(entry, "target_in_camera", "target", "camera", path, where),
            _transform(entry, "effector_in_base", "effector", "base", path, where),
        )
    try:
        camera = Camera(**{**doc["camera"], "dist": tuple(doc["camera"]["dist"])})
    except (KeyError, TypeError) as exc:
        raise SessionError(path, f"camera: {exc}") from None
    points_csv = session_file(folder, "truth_points.csv")
    check_regular_file(points_csv, MAX_TRUTH_BYTES)
    return TargetTruth(
        setup,
        camera,
        _transform(doc, *RIG[setup], path),
        _transform(doc, *MOUNT[setup], path),
        poses,
        dict(doc.get("noise") or {}),
        read_csv_checked(points_csv, POINT_COLUMNS),
    )
