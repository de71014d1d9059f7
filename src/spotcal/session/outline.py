"""What the workflow plans from a raw folder before any job runs (workflow/rules/common.smk).

Snakemake reads this while it builds the DAG, where an exception stops every session, so nothing
here raises: the sessions of a raw folder, those left out with the reason, and of each session
only what decides its jobs (kind, the calibration it names, which truth it has), read with the
loader's limits. Whatever is wrong is left for the session's own stages to report in its
problems.csv; what no stage reads (a name, truth_dots.csv without truth.yaml) is said here.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from ..core.errors import SessionError
from ..core.io import check_regular_file, read_yaml
from .limits import MAX_SESSION_YAML_BYTES, MAX_SESSION_YAML_VALUES, NAME_PATTERN, check_session_name, session_file

KINDS = ("calibration", "static")
TARGET_TYPES = ("four_dots", "chessboard", "charuco", "circles", "asymmetric_circles", "points")
# results/<name>/ of these is not a session's: the planner study writes results/plan_study/
RESERVED = {"plan_study": "results/plan_study/ holds the planner study (docs/planning.md); rename the folder"}


@dataclass(frozen=True)
class Outline:
    """A session as the DAG sees it. ``kind``: what session.yaml says, or "calibration" when it
    says nothing valid (the detect stage then reports why); ``calibration``: the session name a
    static session's ``calibration:`` gives, if it is a valid name (else the loader refuses it)."""

    kind: str = "calibration"
    calibration: str | None = None
    names_calibration: bool = False
    truth: bool = False
    truth_dots: bool = False
    truth_points: bool = False  # truth_points.csv beside truth.yaml (a simulated board session)
    settings_problem: str | None = None  # why session.yaml cannot be read or its kind used, if so
    target: str = "four_dots"  # the target type of a spotcal-session/2 (four_dots when not one of TARGET_TYPES)
    named_files: dict = field(
        default_factory=dict
    )  # observations, target_points: the /2 files it names that are usable
    robot: bool = False  # session.yaml names the arm's URDF: the planner has a robot to plan for
    cartesian: bool = False  # poses.csv gives effector poses (x, y, z, qx, qy, qz, qw): the planner stays in their hull

    def plans(self, simulated: bool = False) -> bool:
        """Whether the workflow plans the session's next poses (in its calibration job,
        rules/calibrate.smk): a calibration session with an arm to plan for: a URDF, the simulated
        lab's (``simulated``) or, for any target but the four-dot plate (whose planner plans joint
        angles), Cartesian readings to stay near (`spotcal.plan.general`)."""
        return self.kind == "calibration" and (self.robot or simulated or (self.points and self.cartesian))

    @property
    def points(self) -> bool:
        """Whether the session goes the way of any target (detect_points, intrinsics, the engine)
        rather than the four-dot plate's (detect_dots, §3.2, the thesis's methods)."""
        return self.target != "four_dots"


def discover_sessions(raw_dir) -> list[str]:
    """Names of the folders under ``raw_dir`` that hold a session.yaml (of any kind: the detect
    stage says what is wrong with it), sorted; `skipped_sessions` are left out."""
    return [name for name, why in _candidates(raw_dir) if why is None]


def skipped_sessions(raw_dir) -> dict[str, str]:
    """Folders under ``raw_dir`` with a session.yaml that are not analysed, and why (the index lists them)."""
    return {name: why for name, why in _candidates(raw_dir) if why is not None}


def _candidates(raw_dir):
    for path in sorted(Path(raw_dir).glob("*/session.yaml")):
        name = path.parent.name
        try:
            check_session_name(name, path.parent)
        except SessionError as exc:
            yield name, f"skipped: {exc.message}"
            continue
        yield name, (f"skipped: the name {name!r} is reserved: {RESERVED[name]}" if name in RESERVED else None)


def outline(folder) -> Outline:
    """What decides a session's jobs, from ``folder``; never raises."""
    folder = Path(folder)
    doc, problem = _settings(folder)
    kind = doc.get("kind", "calibration")
    if not (isinstance(kind, str) and kind in KINDS):
        kind, problem = "calibration", f"kind {kind!r} is not one of {', '.join(KINDS)}"
    named = doc.get("calibration")
    truth = usable_file(folder, "truth.yaml")
    return Outline(
        kind=kind,
        calibration=named if isinstance(named, str) and NAME_PATTERN.fullmatch(named) else None,
        names_calibration="calibration" in doc,
        truth=truth,
        truth_dots=truth and usable_file(folder, "truth_dots.csv"),
        truth_points=truth and usable_file(folder, "truth_points.csv"),
        settings_problem=problem,
        target=target_type(doc),
        named_files=named_files(doc, folder),
        robot=isinstance(doc.get("robot"), dict),
        cartesian=cartesian_readings(folder),
    )


POSE_COLUMNS = {"x", "y", "z", "qx", "qy", "qz", "qw"}
HEADER_BYTES = 4096


def cartesian_readings(folder: Path) -> bool:
    """Whether poses.csv's header names the effector pose columns (its first line only; never raises)."""
    if not usable_file(folder, "poses.csv"):
        return False
    try:
        with open(folder / "poses.csv", "rb") as handle:
            header = handle.read(HEADER_BYTES).split(b"\n", 1)[0].decode("utf-8", "replace")
    except OSError:
        return False
    return POSE_COLUMNS <= {name.strip() for name in header.split(",")}


def named_files(doc: dict, folder: Path) -> dict:
    """The files a spotcal-session/2 names (``observations``, ``target.points``) that are regular files
    inside the session, by key; the loader says what is wrong with the others."""
    target = doc.get("target") if isinstance(doc.get("target"), dict) else {}
    named = {"observations": doc.get("observations"), "target_points": target.get("points")}
    return {key: name for key, name in named.items() if isinstance(name, str) and usable_file(folder, name)}


def target_type(doc: dict) -> str:
    """The target type a session.yaml names (four_dots for /1, and where the type is not one the
    loader knows: its detect stage then says why)."""
    target = doc.get("target") if doc.get("format") == "spotcal-session/2" else None
    kind = target.get("type", "four_dots") if isinstance(target, dict) else "four_dots"
    return kind if isinstance(kind, str) and kind in TARGET_TYPES else "four_dots"


def _settings(folder: Path) -> tuple[dict, str | None]:
    """session.yaml as read, and why it cannot be (the detect stage reports that in problems.csv);
    nothing to say of a session.yaml that is not there (a declared simulated session not made yet)."""
    if not os.path.lexists(folder / "session.yaml"):
        return {}, None
    try:
        doc = read_yaml(session_file(folder, "session.yaml"), MAX_SESSION_YAML_BYTES, MAX_SESSION_YAML_VALUES)
    except SessionError as exc:
        return {}, f"session.yaml {exc.message}"
    return (doc, None) if isinstance(doc, dict) else ({}, None)


def usable_file(folder, name) -> bool:
    """Whether ``folder/name`` is a regular file inside the session folder (links followed only
    inside it; ``os.stat`` only, so a FIFO is never opened)."""
    return _unusable(Path(folder), name) is None


def _unusable(folder: Path, name: str) -> str | None:
    try:
        check_regular_file(session_file(folder, name))
    except SessionError as exc:
        return exc.message
    return None


def truth_notes(folder) -> list[tuple[Path, str]]:
    """(file, warning) for each truth file that is there but will not be read: one that is not a
    regular file inside the folder, and truth_dots.csv without truth.yaml (the accuracy against
    truth starts from truth.yaml's camera_in_base)."""
    folder, notes = Path(folder), []
    for name in ("truth.yaml", "truth_dots.csv"):
        why = _unusable(folder, name) if os.path.lexists(folder / name) else None
        if why:
            notes.append((folder / name, f"warning: ignored: {why}"))
    if usable_file(folder, "truth_dots.csv") and not usable_file(folder, "truth.yaml"):
        notes.append(
            (folder / "truth_dots.csv", "warning: ignored without truth.yaml (the accuracy needs its camera_in_base)")
        )
    return notes
