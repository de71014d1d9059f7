"""New session folders from what a lab already has: robot poses in a controller's format with a
folder of images (`import_poses`), or a ROS 2 bag (`import_bag`); docs/workflow.md, "Importing".

The session is built in a hidden folder beside the target, loaded with `load_session` as every
stage will load it, and only then moved into place, so a failed import leaves nothing behind.
poses.csv carries ``effector_in_base`` as metres and a quaternion (x, y, z, w), so an imported
session is the same as one written by hand. Settings (plate or target, detection, camera, ...)
come from a template session.yaml, or are the thesis's four-dot eye-to-hand defaults. What was
read, merged and dropped goes to import_report.txt in the session folder (the loader ignores it).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..core.camera import Camera
from ..core.errors import SessionError
from ..core.io import read_yaml
from ..core.tftree import TfGap
from ..core.transforms import Transform
from . import bag as rosbag
from .controller import IMAGE_SUFFIXES, POSE_FORMAT, PoseFormat, Readings, list_images, read_poses
from .frames import check_frames
from .load import check_session_name, load_session, validate_session_yaml
from .model import BASE_COLUMNS, FORMAT, POSE_COLUMNS, Capture, Detection, Plate, Session
from .write import session_document, write_session_files

REPORT = "import_report.txt"
RECORDING_KEYS = ("simulation", "description", "observations")  # what a template says of its own recording
NO_CAMERA = (
    "session.yaml has no camera block, so the loader would use the thesis camera (768x576, Appendix C), "
    "which is not yours: add your camera's width, height, fx, fy, cx, cy and dist (k1 k2 p1 p2 k3) "
    "to session.yaml before running the analysis"
)
ESTIMATED_CAMERA = (
    "session.yaml has no camera block: the intrinsics stage estimates it from the board views (camera.json)"
)


@dataclass(frozen=True)
class SamePose:
    """Consecutive frames whose readings differ by no more than this are frames of one arm pose."""

    tolerance_mm: float = 0.05
    tolerance_deg: float = 0.005

    def same(self, a: Transform, b: Transform) -> bool:
        dt_m, da_deg = a.distance_to(b)
        return dt_m * 1e3 <= self.tolerance_mm and da_deg <= self.tolerance_deg


def settings_document(template, source: str) -> tuple[dict, list[str]]:
    """The session.yaml of an import, from ``template`` (a session.yaml) or the thesis defaults, and notes."""
    if template is None:
        defaults = Session("", Path(), "calibration", Camera(), Plate(), Detection(), Capture(), None, pd.DataFrame())
        doc = {k: v for k, v in session_document(defaults).items() if k != "camera"}
        notes = ["settings: the thesis defaults (four-dot plate of thesis §2.1.3, eye-to-hand, Table 3 detection)"]
    else:
        template = Path(template)
        doc = validate_session_yaml(read_yaml(template), template)
        if doc.get("kind", "calibration") != "calibration":
            raise SessionError(
                template, f"kind: {doc['kind']}: an import makes a calibration session (arm poses known)"
            )
        doc = {k: v for k, v in doc.items() if k not in RECORDING_KEYS}
        notes = [f"settings: from {template}"]
    doc["description"] = f"imported from {source}"
    return doc, notes


def pose_ids(poses: list[Transform], same: SamePose) -> list[int]:
    """Pose number of each frame: a new one wherever the reading changes from the frame before."""
    ids = [0] * len(poses)
    for i in range(1, len(poses)):
        ids[i] = ids[i - 1] + (not same.same(poses[i - 1], poses[i]))
    return ids


def poses_table(files: list[str], poses: list[int], effector_in_base: list[Transform]) -> pd.DataFrame:
    """poses.csv as the loader reads it: frame, pose, file, x, y, z (m), qx, qy, qz, qw."""
    values = np.array([np.r_[t.translation_m, t.quat_xyzw] for t in effector_in_base]).reshape(-1, 7)
    table = pd.DataFrame({"frame": np.arange(len(files)), "pose": poses, "file": files})
    return pd.concat([table, pd.DataFrame(values, columns=POSE_COLUMNS)], axis=1)[BASE_COLUMNS + POSE_COLUMNS]


@contextmanager
def new_session(folder) -> Iterator[Path]:
    """A hidden folder to build the session ``folder`` in, moved into place when the block succeeds."""
    folder = Path(folder)
    check_session_name(folder.absolute().name, folder)
    if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
        raise SessionError(folder, "already exists and is not empty: import into a new folder")
    folder.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(dir=folder.parent, prefix=".spotcal-import-"))
    try:
        staged = work / folder.absolute().name
        staged.mkdir()
        yield staged
        os.replace(staged, folder)  # onto an absent or empty folder, in one step
    finally:
        shutil.rmtree(work, ignore_errors=True)


def finish(staged: Path, folder: Path, document: dict, table: pd.DataFrame, settings=None) -> Session:
    """Write session.yaml and poses.csv; the session as `load_session` reads it.

    A problem is named in the file the user can fix: the template for a setting, else the file as
    it would have been in ``folder``, not in the hidden one.
    """
    write_session_files(staged, document, table)
    try:
        return load_session(staged)
    except SessionError as exc:
        if settings is not None and exc.path == staged / "session.yaml":
            raise SessionError(settings, exc.message, None) from None
        where = Path(folder) / exc.path.relative_to(staged) if exc.path.is_relative_to(staged) else exc.path
        raise SessionError(where, exc.message, exc.row) from None


def write_report(staged: Path, report: list[str], fmt: PoseFormat | None = None) -> None:
    """import_report.txt and, for a pose file, how it wrote its poses (`POSE_FORMAT`)."""
    described = None if fmt is None else {"units": fmt.units, "rotation": fmt.rotation, "pose_is": fmt.pose_is}
    write_session_files(staged, extra={REPORT: "\n".join(report) + "\n", POSE_FORMAT: described})


def _frames_of(readings: Readings, images, frames_per_pose: int, path: Path) -> list[tuple[int, str]]:
    """(reading, image name) of every frame: the ``file`` column, else N images per line in order."""
    images_dir = Path(images)
    if readings.files is not None:
        seen = {}
        for line, name in zip(readings.lines, readings.files):
            if Path(name).is_absolute() or ".." in Path(name).parts or not (images_dir / name).is_file():
                raise SessionError(path, f"image {name!r} not found in {images_dir}", line)
            if name in seen:
                raise SessionError(path, f"image {name!r} listed again (first on line {seen[name]})", line)
            seen[name] = line
        return list(enumerate(readings.files))
    names, _ = list_images(images_dir)
    if len(names) != len(readings.lines) * frames_per_pose:
        raise SessionError(
            images_dir,
            f"{len(names)} images ({', '.join(IMAGE_SUFFIXES)}), but {path.name} has {len(readings.lines)} poses "
            f"x {frames_per_pose} images per pose = {len(readings.lines) * frames_per_pose}",
        )
    return [(i // frames_per_pose, name) for i, name in enumerate(names)]


def _pose_column_ids(readings: Readings, frames, same: SamePose, path: Path) -> list[int]:
    """Pose numbers from the ``pose`` column, in order of first appearance; one reading per pose."""
    first: dict[str, int] = {}
    for reading, _ in frames:
        value = readings.poses[reading]
        start = first.setdefault(value, reading)
        if not same.same(readings.effector_in_base[start], readings.effector_in_base[reading]):
            dt_m, da_deg = readings.effector_in_base[start].distance_to(readings.effector_in_base[reading])
            raise SessionError(
                path,
                f"pose {value}: the reading differs from line {readings.lines[start]} by {dt_m * 1e3:.3g} mm, "
                f"{da_deg:.3g} deg; the frames of one pose need one arm reading",
                readings.lines[reading],
            )
    order = list(dict.fromkeys(readings.poses[r] for r, _ in frames))
    return [order.index(readings.poses[r]) for r, _ in frames]


def import_poses(
    folder, poses_file, images, fmt: PoseFormat, frames_per_pose: int = 1, settings=None, same: SamePose = SamePose()
) -> list[str]:
    """A session in ``folder`` from a controller's pose file and a folder of images; the report's lines."""
    poses_file, images = Path(poses_file), Path(images)
    readings = read_poses(poses_file, fmt)
    if readings.files is not None and frames_per_pose != 1:
        raise SessionError(poses_file, "has a file column, so each line is one image: drop --frames-per-pose")
    frames = _frames_of(readings, images, frames_per_pose, poses_file)
    effector = [readings.effector_in_base[r] for r, _ in frames]
    if readings.poses is not None:
        ids = _pose_column_ids(readings, frames, same, poses_file)
    else:
        ids = pose_ids(effector, same)
    document, notes = settings_document(settings, poses_file.name)
    _, ignored = list_images(images)
    report = [
        f"spotcal import: {poses_file} and {images}",
        f"poses: {len(readings.lines)} lines (lines {readings.lines[0]}..{readings.lines[-1]}), position in "
        f"{fmt.units}, rotation {fmt.rotation}, each line {fmt.pose_is}",
        f"frames: {len(frames)} images, "
        + ("named by the file column" if readings.files is not None else f"{frames_per_pose} per line in name order"),
        f"arm poses: {max(ids) + 1}" + _merged(readings, frames, ids),
        *([f"ignored in {images}: {', '.join(ignored)}"] if ignored and readings.files is None else []),
        *notes,
        *(
            []
            if "camera" in document
            else ["NOTE: " + (NO_CAMERA if document["format"] == FORMAT else ESTIMATED_CAMERA)]
        ),
    ]
    with new_session(folder) as staged:
        for _, name in frames:
            (staged / "frames" / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(images / name, staged / "frames" / name)
        table = poses_table([f"frames/{name}" for _, name in frames], ids, effector)
        session = finish(staged, Path(folder), document, table, settings)
        if "camera" in document:  # without one, sizes would be checked against a camera that is not the user's
            report += [
                f"frame {r.frame} ({r.file}): {r.status}: {r.message}" for r in check_frames(session).itertuples()
            ]
        write_report(staged, report, fmt)
    return report


def _merged(readings: Readings, frames, ids: list[int]) -> str:
    """Which lines became one pose, where lines with the same reading were merged."""
    lines: dict[int, list[int]] = {}
    for (reading, _), pose in zip(frames, ids):
        lines.setdefault(pose, [])
        if readings.lines[reading] not in lines[pose]:
            lines[pose].append(readings.lines[reading])
    merged = [f"lines {', '.join(map(str, ls))}" for ls in lines.values() if len(ls) > 1]
    return f" (one pose each, same reading: {'; '.join(merged)})" if merged else ""


@dataclass(frozen=True)
class BagTopics:
    """What to read from a bag: the image and camera_info topics and the two tf frames."""

    image: str
    camera_info: str
    base_frame: str
    effector_frame: str


def import_bag(
    folder, bag, topics: BagTopics, tolerance_s: float = 0.01, settings=None, same: SamePose = SamePose()
) -> list[str]:
    """A session in ``folder`` from a ROS 2 bag; the report's lines (what was kept, what dropped and why)."""
    bag = Path(bag)
    document, notes = settings_document(settings, bag.name)
    tolerance_ns = int(round(tolerance_s * 1e9))
    with rosbag.open_bag(bag) as reader, new_session(folder) as staged:
        camera, infos = rosbag.read_camera(reader, topics.camera_info, bag)
        notes += _camera_note(document, camera)
        document["camera"] = {**vars(camera), "dist": list(camera.dist)}
        tree = rosbag.read_tf(reader, bag)
        frames = (topics.base_frame, topics.effector_frame)
        try:
            chain = tree.chain(*frames)
        except TfGap as exc:
            raise SessionError(bag, str(exc)) from None
        kept, dropped = [], []
        (staged / "frames").mkdir()
        for image in rosbag.read_images(reader, topics.image, tree, frames, tolerance_ns, camera, bag):
            if image.dropped:
                dropped.append(image)
                continue
            (staged / "frames" / f"{image.index:06d}{image.suffix}").write_bytes(image.data)
            kept.append(image)
        if not kept:
            raise SessionError(
                bag,
                f"no image of {topics.image} could be used: "
                + "; ".join(line.strip() for line in _dropped(dropped)[1:3]),
            )
        effector = [Transform.from_matrix(i.effector_in_base, "effector", "base") for i in kept]
        ids = pose_ids(effector, same)
        report = [
            f"spotcal import-bag: {bag}",
            f"camera: {topics.camera_info} ({infos} messages, all the same): {camera.width}x{camera.height}, "
            f"fx {camera.fx:g}, fy {camera.fy:g}, cx {camera.cx:g}, cy {camera.cy:g}, dist {list(camera.dist)}",
            "tf: " + _chain_text(chain, *frames),
            f"pairing: tf at each image's header.stamp, tolerance {tolerance_s:g} s: interpolated between the "
            "messages either side when both are within it, else the nearest message within it",
            f"kept: {len(kept)} of {len(kept) + len(dropped)} images of {topics.image}, in {max(ids) + 1} arm poses"
            + _how(kept),
            *_dropped(dropped),
            *notes,
        ]
        table = poses_table([f"frames/{i.index:06d}{i.suffix}" for i in kept], ids, effector)
        finish(staged, Path(folder), document, table, settings)
        write_report(staged, report)
    return report


def _camera_note(document: dict, camera: Camera) -> list[str]:
    given = document.get("camera")
    if given is None:
        return ["camera: from camera_info"]
    if Camera(**{**given, "dist": tuple(given["dist"])}) == camera:
        return ["camera: from camera_info (the same as the template's)"]
    return ["NOTE: camera from camera_info, not the template's camera block, which differs from it"]


def _chain_text(chain, base: str, effector: str) -> str:
    to_base, to_effector = chain
    links = [
        f"{link.parent} -> {link.child} ({'static' if link.static else 'dynamic'})" for link in to_base + to_effector
    ]
    via = f" (up from {base} to their common frame, then down)" if to_base else ""
    return f"{effector} in {base} through {', '.join(links) or 'no link: the same frame'}{via}"


def _how(kept) -> str:
    counts = {k: sum(k in i.how for i in kept) for k in ("interpolated", "nearest")}
    return f"; images with a link interpolated: {counts['interpolated']}, with a nearest message: {counts['nearest']}"


def _dropped(dropped) -> list[str]:
    if not dropped:
        return ["dropped: none"]
    return [f"dropped: {len(dropped)} image(s)"] + [
        f"  image {i.index} (stamp {i.stamp_ns / 1e9:.9f} s): {i.dropped}" for i in dropped
    ]
