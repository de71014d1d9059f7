"""The one loader of ``spotcal-session/1`` and ``/2`` (docs/session-format.md): session.yaml, the
legacy spots.cfg beside it, poses.csv and, in /2, the target's files and observations.csv,
validated, within the limits of `spotcal.session.limits` (the sessions of a raw folder are found
by `spotcal.session.outline`).

Every problem found is raised as `SessionError` naming the file and, where there is one, the row,
so that callers can report it without a traceback.
"""

from __future__ import annotations

import functools
from dataclasses import replace
from importlib import resources
from pathlib import Path

import fastjsonschema
import numpy as np
import yaml

from ..core.camera import Camera
from ..core.errors import SessionError
from ..core.io import read_yaml
from ..core.transforms import Transform
from . import format2
from .frames import blank_files, read_frames_table
from .legacy import read_legacy_config
from .limits import (
    MAX_OBSERVATIONS_BYTES,
    MAX_POSES_CSV_BYTES,
    MAX_SESSION_YAML_BYTES,
    MAX_SESSION_YAML_VALUES,
    check_pixels,
    check_session_name,
    named_file,
    optional_session_file,
    session_file,
)
from .model import FORMAT, FORMAT_2, FORMATS, STATIC_COLUMNS, Capture, Detection, HSVBox, Plate, RobotRef, Session
from .observations import read_observations


def _schema() -> dict:
    """session.schema.yaml, parsed by libyaml where PyYAML has it: the same document (our own file) in
    a tenth of the pure-Python parser's 15 ms, which every job that reads a session pays."""
    text = (resources.files("spotcal.session") / "session.schema.yaml").read_text()
    return yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


@functools.cache
def _schema_check():
    """The schema compiled to a Python function (a few milliseconds; jsonschema's import alone builds
    its format checkers' grammars for about a second). Like the check it replaces, no formats and no
    defaults filled in: the document is only read."""
    return fastjsonschema.compile(_schema(), use_default=False, use_formats=False)


def _first_schema_error(doc) -> str | None:
    """jsonschema's message for the first error (by path), as docs/session-format.md and problems.csv
    word it; imported only for a document the compiled check refused."""
    import jsonschema

    errors = sorted(jsonschema.Draft202012Validator(_schema()).iter_errors(doc), key=lambda e: list(e.path))
    if not errors:
        return None
    where = "/".join(str(p) for p in errors[0].path) or "(top level)"
    return f"{where}: {errors[0].message}"


def validate_session_yaml(doc, path: Path) -> dict:
    if not isinstance(doc, dict):
        raise SessionError(path, "expected a mapping with at least 'format: spotcal-session/1'")
    fmt = doc.get("format")
    if fmt not in FORMATS:
        raise SessionError(path, f"unknown format {fmt!r}; this version reads '{FORMAT}' and '{FORMAT_2}'")
    try:
        _schema_check()(doc)
    except fastjsonschema.JsonSchemaException:
        message = _first_schema_error(doc)
        if message:
            raise SessionError(path, message) from None
    format2.refuse_other_format_keys(doc, path)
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


MAX_FIELD_DEG = 170.0  # wider than any lens the pinhole model (with OpenCV's distortion) describes
MIN_FOCAL_SHARE = 0.5 / np.tan(np.radians(MAX_FIELD_DEG / 2))  # of the image's larger side: fx, fy at least


def _check_settings(camera: Camera, detection: Detection, capture: Capture, path: Path) -> None:
    numbers = {**{f"camera/{k}": v for k, v in vars(camera).items()}, "capture/max_error": capture.max_error}
    for name, value in numbers.items():
        if not np.isfinite(np.asarray(value, dtype=float)).all():
            raise SessionError(path, f"{name}: {value} is not a finite number")
    if capture.pic_count > capture.max_pic:
        raise SessionError(
            path, f"capture: pic_count {capture.pic_count} > max_pic {capture.max_pic}: no pose could ever finish"
        )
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
    too_large = check_pixels(camera.width, camera.height)
    if too_large:
        raise SessionError(path, f"camera: width x height {too_large}")
    least = max(camera.width, camera.height) * MIN_FOCAL_SHARE
    for name in ("fx", "fy"):
        if getattr(camera, name) < least:
            raise SessionError(
                path,
                f"camera: {name} {getattr(camera, name):g} is less than any lens gives on a {camera.width}x"
                f"{camera.height} image ({least:.3g} px: a {MAX_FIELD_DEG:g}° field of view); {name} is in pixels "
                "(the focal length divided by the pixel pitch), not millimetres",
            )


def load_session(folder) -> Session:
    """Read and validate ``folder/session.yaml``, ``folder/poses.csv`` and the files they name."""
    folder = Path(folder)
    check_session_name(folder.absolute().name, folder)
    yaml_path = session_file(folder, "session.yaml")
    doc = validate_session_yaml(read_yaml(yaml_path, MAX_SESSION_YAML_BYTES, MAX_SESSION_YAML_VALUES), yaml_path)
    if doc["format"] == FORMAT:
        return _four_dot_session(folder, doc, yaml_path)
    if doc.get("target", {}).get("type", "four_dots") == "four_dots":
        session = _four_dot_session(folder, _four_dots_as_1(doc, yaml_path), yaml_path)
        session.format = FORMAT_2
        return session
    return _board_session(folder, doc, yaml_path)


def _four_dot_session(folder: Path, doc: dict, yaml_path: Path) -> Session:
    camera, plate, detection, capture = _settings(doc, yaml_path, _legacy_settings(folder))
    robot = RobotRef(**doc["robot"]) if "robot" in doc else None
    kind = doc.get("kind", "calibration")
    table, effector = read_frames_table(
        named_file(folder, "poses.csv", max_bytes=MAX_POSES_CSV_BYTES), folder, robot, kind, STATIC_COLUMNS
    )
    return Session(
        folder.absolute().name,
        folder,
        kind,
        camera,
        plate,
        detection,
        capture,
        robot,
        table,
        effector,
        doc.get("calibration"),
    )


def _four_dots_as_1(doc: dict, yaml_path: Path) -> dict:
    """A /2 four-dot session.yaml as the /1 one it means: the plate from ``target``, a full camera."""
    format2.check_setup(doc, "four_dots", yaml_path)
    format2.camera_2(doc, False, yaml_path)
    spec = doc.get("target", {})
    format2.check_target_keys(spec | {"type": "four_dots"}, "eye_to_hand", yaml_path)
    plate = {"side": spec.get("side", Plate().side_m), "in_effector_known": spec.get("mount_known", True)}
    if "in_effector" in spec:
        plate["in_effector"] = spec["in_effector"]
    return {k: v for k, v in doc.items() if k not in format2.ONLY_2} | {"plate": plate}


def _board_session(folder: Path, doc: dict, yaml_path: Path) -> Session:
    """A /2 session whose target is a board or a set of points."""
    target = format2.board_target(doc, folder, yaml_path)
    format2.check_setup(doc, target.type, yaml_path)
    camera, image_size = format2.camera_2(doc, target.planar, yaml_path)
    if camera is not None:
        _check_settings(camera, Detection(), Capture(), yaml_path)
    robot = RobotRef(**doc["robot"]) if "robot" in doc else None
    observations = _observations_path(doc, folder)
    table, effector = read_frames_table(
        named_file(folder, "poses.csv", max_bytes=MAX_POSES_CSV_BYTES),
        folder,
        robot,
        "calibration",
        (),
        files_optional=observations is not None,
    )
    if observations is not None and camera is None and image_size is None and blank_files(table).all():
        raise SessionError(yaml_path, "camera: no frame has an image to take the size from; give width and height")
    session = Session(
        folder.absolute().name,
        folder,
        "calibration",
        camera,
        Plate(),
        Detection(),
        Capture(),
        robot,
        table,
        effector,
        setup=format2.setup_of(doc),
        target=target,
        observations=observations,
        format=FORMAT_2,
        image_size=image_size,
        distortion=format2.distortion_of(doc, yaml_path),
    )
    if observations is not None:
        read_observations(observations, table, target.count, session.frame_size)
    return session


def _observations_path(doc: dict, folder: Path) -> Path | None:
    """observations.csv as session.yaml names it: a regular file inside the session folder (`named_file`)."""
    if "observations" not in doc:
        return None
    return named_file(folder, str(doc["observations"]), "observations", MAX_OBSERVATIONS_BYTES)


def _legacy_settings(folder: Path) -> dict:
    """Settings from a FraDIA ``spots.cfg`` beside session.yaml (session.yaml wins on conflicts)."""
    cfg = optional_session_file(folder, "spots.cfg")
    return read_legacy_config(cfg) if cfg else {}
