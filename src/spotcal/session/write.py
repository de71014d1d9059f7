"""The one writer of session folders: session.yaml, poses.csv and any other files of the session
(`write_session_files`; the simulator, the importer and the tests' fixtures write through it), and
the session.yaml of a loaded `Session` (`session_document`, either format)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import yaml

from ..core.camera import DISTORTION
from ..core.io import write_text, write_yaml
from ..core.tables import write_csv
from .model import FORMAT, FORMAT_2, Session
from .targets import MOUNT_KEY

# session.yaml target key -> Target attribute
BOARD_KEYS = {
    "pattern": "pattern",
    "square": "square_m",
    "marker": "marker_m",
    "dictionary": "dictionary",
    "spacing": "spacing_m",
}


def session_document(session: Session) -> dict:
    """The session.yaml mapping that `load_session` reads back as ``session``'s settings."""
    if session.format == FORMAT_2 and session.target.type != "four_dots":
        return _document_2(session)
    if session.format == FORMAT_2:
        doc = _document_1(session)
        del doc["plate"]
        return {**doc, "format": FORMAT_2, "setup": session.setup, "target": _target_block(session)}
    return _document_1(session)


def _document_1(session: Session) -> dict:
    cam, plate, det, cap = session.camera, session.plate, session.detection, session.capture
    doc = {
        "format": FORMAT,
        "kind": session.kind,
        "camera": {**vars(cam), "dist": list(cam.dist)},
        "plate": {
            "side": plate.side_m,
            "in_effector": plate.in_effector.matrix.tolist(),
            "in_effector_known": plate.in_effector_known,
        },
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


def _target_block(session: Session) -> dict:
    target = session.target
    block = {"type": target.type}
    if target.type == "four_dots":
        block["side"] = session.plate.side_m
    for key, attribute in BOARD_KEYS.items():
        if getattr(target, attribute) is not None:
            value = getattr(target, attribute)
            block[key] = list(value) if key == "pattern" else value
    if target.type == "charuco":
        block["legacy"] = target.legacy
    if target.points_file is not None:
        block["points"] = target.points_file.relative_to(session.folder).as_posix()
    if target.mount_stated:
        block[MOUNT_KEY[session.setup]] = target.mount.matrix.tolist()
    block["mount_known"] = target.mount_known
    return block


def _document_2(session: Session) -> dict:
    doc = {"format": FORMAT_2, "kind": session.kind, "setup": session.setup}
    if session.camera is not None:
        doc["camera"] = {**vars(session.camera), "dist": list(session.camera.dist)}
    elif session.image_size is not None:
        doc["camera"] = dict(zip(("width", "height"), session.image_size))
    doc["target"] = _target_block(session)
    if session.observations is not None:
        doc["observations"] = session.observations.relative_to(session.folder).as_posix()
    if session.distortion != DISTORTION:
        doc["intrinsics"] = {"distortion": list(session.distortion)}
    if session.robot is not None:
        doc["robot"] = vars(session.robot).copy()
    return doc


def write_session_files(folder, document=None, poses=None, extra=None, as_given=False) -> Path:
    """Write session.yaml (the mapping ``document``), poses.csv (the table ``poses``) and the ``extra``
    files (relative name -> a mapping written as YAML, a table as CSV, or text) in ``folder``, each
    unless None; images are the caller's.

    By default as every stage writes: `core.io.write_yaml` (keys sorted, floats at
    `core.io.FLOAT_FORMAT`) and `core.tables.write_csv`. ``as_given`` keeps the mappings' key order
    as given and writes tables' floats at 9 decimals: the simulator's sessions, whose bytes
    benchmarks/simulate.py checks, are written so.
    """
    folder = Path(folder)
    files = {"session.yaml": document, "poses.csv": poses, **(extra or {})}
    for name, content in ((n, c) for n, c in files.items() if c is not None):
        path = folder / name
        if isinstance(content, pd.DataFrame):
            _write_table(path, content, as_given)
        elif isinstance(content, dict):
            _write_mapping(path, content, as_given)
        else:
            write_text(path, content)
    return folder


def _write_table(path: Path, table: pd.DataFrame, as_given: bool) -> None:
    if as_given:
        write_text(path, table.to_csv(index=False, float_format="%.9f", lineterminator="\n"))
    else:
        write_csv(path, table)


def _write_mapping(path: Path, document: dict, as_given: bool) -> None:
    if as_given:
        write_text(path, yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=120))
    else:
        write_yaml(path, document)
