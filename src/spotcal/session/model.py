"""The session formats ``spotcal-session/1`` and ``/2`` as data: what a loaded session is
(docs/session-format.md). A ``/1`` session is a ``/2`` one with the four-dot plate, eye-to-hand."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..core.camera import DISTORTION, Camera
from ..core.transforms import Transform
from .targets import Target

FORMAT = "spotcal-session/1"
FORMAT_2 = "spotcal-session/2"
FORMATS = (FORMAT, FORMAT_2)
POSE_COLUMNS = ["x", "y", "z", "qx", "qy", "qz", "qw"]
BASE_COLUMNS = ["frame", "pose", "file"]
STATIC_COLUMNS = ["height", "tilt", "gx", "gy", "gz"]  # what is known of a static session's plate

# Thesis §2.1.3: h = 0.002 m (half thickness, rounded), d = 0.097 m.
_S = math.sqrt(0.5)
THESIS_PLATE_IN_EFFECTOR = np.array([[0, 0, 1, 0.002], [-_S, _S, 0, 0], [-_S, -_S, 0, 0.097], [0, 0, 0, 1.0]])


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


def four_dot_target(plate: Plate) -> Target:
    """The plate as a `Target`: dots 1..4 are points 0..3, mounted as ``plate_in_effector``."""
    return Target("four_dots", plate.dots_in_plate_m, plate.in_effector, plate.in_effector_known)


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
    """A loaded, validated session. ``frames`` has one row per frame, in file order.

    ``camera`` is None where a ``/2`` session leaves the intrinsics to be estimated from its own
    board views (``image_size`` then holds the stated width and height, if any). ``target`` of a
    four-dot session is always the one `plate` describes.
    """

    name: str
    folder: Path
    kind: str
    camera: Camera | None
    plate: Plate
    detection: Detection
    capture: Capture
    robot: RobotRef | None
    frames: pd.DataFrame
    effector_in_base: list[Transform] | None = None  # one per row of ``frames``; None for static
    calibration: str | None = None  # static sessions: the calibration session that maps them to base
    setup: str = "eye_to_hand"  # or eye_in_hand: camera on the effector, target fixed in the base
    target: Target | None = None
    observations: Path | None = None  # observations.csv: points already detected (no image is read)
    format: str = FORMAT
    image_size: tuple[int, int] | None = None  # (width, height) stated without intrinsics
    distortion: tuple[str, ...] = DISTORTION  # coefficients the intrinsics estimate; the others are 0

    def __post_init__(self):
        if self.target is None or self.target.type == "four_dots":
            self.target = four_dot_target(self.plate)

    @property
    def frame_size(self) -> tuple[int, int] | None:
        """(width, height) every frame must have, where session.yaml says."""
        return (self.camera.width, self.camera.height) if self.camera is not None else self.image_size

    def frame_path(self, row: int) -> Path:
        return self.folder / str(self.frames["file"].iloc[row])

    @property
    def poses(self) -> list[int]:
        return sorted(self.frames["pose"].unique().tolist())


def joint_columns(columns) -> list[str]:
    """The ``q1..qN`` joint-angle columns, in joint order."""
    return sorted((c for c in columns if c.startswith("q") and c[1:].isdigit()), key=lambda c: int(c[1:]))
