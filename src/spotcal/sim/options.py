"""Every knob of the simulator, with its help text: simulate_session keywords and CLI flags alike."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from ..core.lab import REPEATABILITY_DEG, REPEATABILITY_M

POSE_SPREADS = ("lab", "wide")  # `boards.E2H_SPREADS`
BOARD_SCENARIOS = ("chessboard", "charuco", "circles", "asymmetric_circles")


def _opt(default, help_text: str, **extra):
    return field(default=default, metadata={"help": help_text, **extra})


def _board_opt(default, help_text: str, **extra):
    """An option of the board scenarios only: recorded only in their sessions, so the four-dot
    scenarios' files stay as they were."""
    return _opt(default, f"board scenarios: {help_text}", scenarios=BOARD_SCENARIOS, **extra)


@dataclass(frozen=True)
class Options:
    # scenario shape (None: the scenario's own default, see docs/simulator.md)
    poses: int | None = _opt(None, "arm poses (lab: 17) or plate placements / levels of a static scenario")
    frames: int | None = _opt(None, "frames per pose (lab 10, still 30, height/tilt/dot_search 10)")
    distance_m: float = _opt(1.10, "still: plate depth below the camera (along its optical axis), metres")
    step_m: float = _opt(0.02, "height: rise per level; tilt: rise of the raised side per step, metres")
    calibration: str = _opt("lab", "dot_search: the calibration session named in session.yaml")
    # image formation
    noise_sigma: float = _opt(1.5, "sensor noise, grey levels (1 sigma, luminance, PAL-like horizontal correlation)")
    chroma_noise_sigma: float = _opt(
        0.0,
        "colour noise, grey levels (1 sigma of the U, V samples at PAL chroma resolution); 4 gives thesis-like jitter"
        " but ~50 %% larger PNGs, so it is off by default (docs/simulator.md)",
    )
    lighting: bool = _opt(True, "brightness and colour of the plate change with distance; lamp fall-off over the image")
    supersample: int = _opt(8, "sub-samples per pixel side for the anti-aliased plate and dots")
    stray_objects: int = _opt(0, "stray dot-sized green/red objects on the table and belt")
    glare: bool = _opt(False, "a specular highlight on the plate at every pose, sometimes over a dot")
    missing_dot: int = _opt(0, "dot 1..4 missing from the plate (0: none)")
    occluded_frames: float = _opt(0.0, "fraction of frames in which one dot is hidden by a grey object")
    motion_blur_px: float = _opt(0.0, "blur length, pixels, of the first frame at each pose (arm still settling)")
    # what the robot reports
    repeatability_m: float = _opt(REPEATABILITY_M, "robot pose-reporting noise, metres (1 sigma per axis, per pose)")
    repeatability_deg: float = _opt(
        REPEATABILITY_DEG, "robot pose-reporting noise, degrees (1 sigma per axis, per pose)"
    )
    joint_offsets_deg: tuple[float, ...] | None = _opt(
        None, "encoder zero offsets q1..q6 added to the reported joints, degrees (uncalibrated kinematics)", nargs=6
    )
    position_error: tuple[float, ...] | None = _board_opt(
        None,
        "an affine error of the reported effector positions: the true position is t + B (t - t_mean) of the reported"
        " t, t_mean the poses' mean; B row-major, 9 values, metres per metre",
        nargs=9,
        metavar="B",
    )
    corrupt_pose: int | None = _opt(None, "pose whose reported reading is wrong by 5 cm and 5 degrees")
    upside_down_poses: int = _opt(
        0,
        "poses at which the plate went back in upside down (turned 180 deg in its plane: red dot where dot 3 belongs)",
    )
    plate_offset_m: float = _opt(
        0.0, "true plate_in_effector is off the session.yaml one by this much (then in_effector_known: false)"
    )
    plate_offset_deg: float = _opt(0.0, "rotation part of that offset, degrees")
    # board targets (spotcal-session/2)
    setup: str = _board_opt(
        "eye_to_hand", "eye_to_hand (board on the effector, the lab camera) or eye_in_hand (camera on the effector)"
    )
    pose_spread: str = _board_opt(
        "lab",
        "eye_to_hand: how widely the held board's poses spread: lab (0.55-0.8 m from the camera, spin 60 deg,"
        " tilt 35 deg) or wide (0.5-0.85 m, any heading, tilt 50 deg: the joints spread further)",
    )
    camera_in_session: bool = _board_opt(
        True, "write the camera into session.yaml (false: leave it out, to be estimated from the board views)"
    )
    megapixels: float | None = _board_opt(
        None, "image size: the thesis camera's 768 x 576 pixels scaled to about this many million (same view and lens)"
    )

    def __post_init__(self):
        if not 0 <= self.missing_dot <= 4:
            raise ValueError(f"missing_dot must be 0..4, got {self.missing_dot}")
        if not 0 <= self.occluded_frames <= 1:
            raise ValueError(f"occluded_frames must be a fraction 0..1, got {self.occluded_frames}")
        if self.joint_offsets_deg is not None and len(self.joint_offsets_deg) != 6:
            raise ValueError(f"joint_offsets_deg needs 6 values, got {len(self.joint_offsets_deg)}")
        if self.position_error is not None and len(self.position_error) != 9:
            raise ValueError(f"position_error needs 9 values (B row-major), got {len(self.position_error)}")
        if self.upside_down_poses < 0:
            raise ValueError(f"upside_down_poses must be >= 0, got {self.upside_down_poses}")
        if self.supersample < 1:
            raise ValueError("supersample must be at least 1")
        if self.megapixels is not None and self.megapixels <= 0:
            raise ValueError(f"megapixels must be positive, got {self.megapixels}")
        if self.setup not in ("eye_to_hand", "eye_in_hand"):
            raise ValueError(f"setup must be eye_to_hand or eye_in_hand, got {self.setup!r}")
        if self.pose_spread not in POSE_SPREADS:
            raise ValueError(f"pose_spread must be one of {', '.join(POSE_SPREADS)}, got {self.pose_spread!r}")
        if self.pose_spread != "lab" and self.setup != "eye_to_hand":
            raise ValueError(f"pose_spread {self.pose_spread} is an eye_to_hand option")

    @classmethod
    def from_keywords(cls, **keywords) -> "Options":
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(keywords) - known)
        if unknown:
            raise ValueError(f"unknown simulator option(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
        for name in ("joint_offsets_deg", "position_error"):
            if keywords.get(name) is not None:
                keywords[name] = tuple(float(x) for x in keywords[name])
        return cls(**keywords)

    def record(self, scenario: str) -> dict:
        """The options of ``scenario`` as plain YAML-able values (session.yaml ``simulation.options``)."""
        out = {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if scenario in f.metadata.get("scenarios", (scenario,))
        }
        for name in ("joint_offsets_deg", "position_error"):
            if out.get(name) is not None:
                out[name] = list(out[name])
        return out

    @property
    def in_effector_known(self) -> bool:
        return self.plate_offset_m == 0 and self.plate_offset_deg == 0
