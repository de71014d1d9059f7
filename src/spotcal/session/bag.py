"""A ROS 2 bag as a session's parts, read with the ``rosbags`` library (no ROS install needed):
images of one topic, the camera's intrinsics from its ``camera_info`` and the arm's pose at each
image's stamp from ``/tf`` and ``/tf_static`` (`spotcal.core.tftree`).

Images are ``sensor_msgs/Image`` (raw: rgb8, bgr8, mono8, mono16; written as lossless PNG) or
``sensor_msgs/CompressedImage`` (JPEG or PNG; kept byte for byte). An image's time is its
``header.stamp`` (the bag's record time where a driver left the stamp zero). Nothing here writes.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.typesys import Stores, get_typestore

from ..core.camera import Camera
from ..core.errors import SessionError
from ..core.tftree import TfGap, TfTree

RAW = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
TF_TOPICS = {"/tf": False, "/tf_static": True}  # topic -> its links are static
# encoding -> (channels, dtype); rgb8 is turned into OpenCV's BGR order before writing
RAW_ENCODINGS = {"rgb8": (3, np.uint8), "bgr8": (3, np.uint8), "mono8": (1, np.uint8), "mono16": (1, np.uint16)}
SIGNATURES = {b"\x89PNG\r\n\x1a\n": ".png", b"\xff\xd8\xff": ".jpg"}
QUATERNION_TOLERANCE = 1e-3
DEFAULT_STORE = Stores.ROS2_HUMBLE  # for bags that carry no message definitions of their own


@dataclass
class BagImage:
    """One message of the image topic: its pose and encoded file, or why it was dropped."""

    index: int  # among the topic's messages, from 0
    stamp_ns: int
    effector_in_base: np.ndarray | None = None
    data: bytes | None = None
    suffix: str = ".png"
    dropped: str | None = None
    how: list[str] = field(default_factory=list)  # how each dynamic tf link was found


@contextmanager
def open_bag(path) -> Iterator[AnyReader]:
    """The bag folder ``path`` opened for reading; a missing or unreadable bag is a `SessionError`."""
    path = Path(path)
    try:
        reader = AnyReader([path], default_typestore=get_typestore(DEFAULT_STORE))
        reader.open()
    except (AnyReaderError, FileNotFoundError, OSError) as exc:
        raise SessionError(path, f"cannot read the bag ({exc})") from None
    try:
        yield reader
    finally:
        reader.close()


def connections(reader: AnyReader, topic: str, types: tuple[str, ...], path: Path):
    """The connections of ``topic``, which must exist and carry one of ``types``."""
    found = [c for c in reader.connections if c.topic == topic]
    if not found:
        raise SessionError(path, f"no topic {topic!r}; the bag has {', '.join(sorted(reader.topics)) or 'none'}")
    wrong = sorted({c.msgtype for c in found} - set(types))
    if wrong:
        raise SessionError(path, f"topic {topic!r} carries {', '.join(wrong)}, expected {' or '.join(types)}")
    return found


def stamp_ns(header, record_ns: int) -> int:
    stamp = int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)
    return stamp or record_ns


def camera_from_info(info, path: Path, topic: str) -> Camera:
    """A sensor_msgs/CameraInfo as the session's camera: K, plumb_bob D (already OpenCV's k1 k2 p1 p2 k3)."""
    where = f"{topic}: "
    k = np.asarray(info.k, float)
    d = np.asarray(info.d, float)
    if info.width <= 0 or info.height <= 0 or k.shape != (9,) or k[0] <= 0 or k[4] <= 0:
        raise SessionError(path, where + f"no calibration ({info.width}x{info.height}, K = {k.tolist()})")
    if k[1] != 0:
        raise SessionError(path, where + f"K has skew {k[1]}; spotcal's camera model has none")
    if max(info.binning_x, info.binning_y) > 1 or info.roi.width not in (0, info.width):
        raise SessionError(path, where + "binned or cropped images (binning, roi): give the full-resolution stream")
    if info.distortion_model not in ("plumb_bob", "rational_polynomial", "") or np.any(d[5:] != 0):
        raise SessionError(
            path,
            where + f"distortion model {info.distortion_model!r} with {len(d)} coefficients; spotcal's lens model "
            "is OpenCV's k1 k2 p1 p2 k3 (plumb_bob, or rational_polynomial with k4 = k5 = k6 = 0)",
        )
    dist = tuple(float(v) for v in np.r_[d[:5], np.zeros(5 - min(len(d), 5))])
    return Camera(int(info.width), int(info.height), float(k[0]), float(k[4]), float(k[2]), float(k[5]), dist)


def read_camera(reader: AnyReader, topic: str, path: Path) -> tuple[Camera, int]:
    """The camera of every message on ``topic`` (they must agree) and how many there were."""
    cameras = [
        camera_from_info(reader.deserialize(raw, c.msgtype), path, topic)
        for c, _, raw in reader.messages(connections(reader, topic, (CAMERA_INFO,), path))
    ]
    if not cameras:
        raise SessionError(path, f"topic {topic!r} has no messages")
    differ = [i for i, c in enumerate(cameras) if c != cameras[0]]
    if differ:
        raise SessionError(path, f"{topic}: message {differ[0]} differs from the first; the intrinsics changed mid-bag")
    return cameras[0], len(cameras)


def read_tf(reader: AnyReader, path: Path) -> TfTree:
    """Every link of /tf and /tf_static."""
    tree = TfTree()
    present = [c for c in reader.connections if c.topic in TF_TOPICS]
    if not present:
        raise SessionError(path, f"no /tf or /tf_static; the bag has {', '.join(sorted(reader.topics))}")
    for topic in sorted({c.topic for c in present}):
        for c, record_ns, raw in reader.messages(connections(reader, topic, (TF_MESSAGE,), path)):
            for t in reader.deserialize(raw, c.msgtype).transforms:
                _add_link(tree, t, record_ns, TF_TOPICS[topic], path, topic)
    tree.finish()
    return tree


def _add_link(tree: TfTree, t, record_ns: int, static: bool, path: Path, topic: str) -> None:
    r, p = t.transform.rotation, t.transform.translation
    quat = np.array([r.x, r.y, r.z, r.w], float)
    norm = float(np.linalg.norm(quat))
    name = f"{topic} {t.header.frame_id} -> {t.child_frame_id}"
    if not np.isfinite(quat).all() or abs(norm - 1) > QUATERNION_TOLERANCE:
        raise SessionError(path, f"{name}: quaternion has norm {norm:.6f}, not 1")
    try:
        tree.add(
            t.header.frame_id, t.child_frame_id, stamp_ns(t.header, record_ns), [p.x, p.y, p.z], quat / norm, static
        )
    except ValueError as exc:
        raise SessionError(path, f"{name}: {exc}") from None


def decode_raw(message) -> np.ndarray:
    """A sensor_msgs/Image as an OpenCV array (BGR or grey); `ValueError` saying what is wrong."""
    if message.encoding not in RAW_ENCODINGS:
        raise ValueError(f"encoding {message.encoding!r}; readable: {', '.join(RAW_ENCODINGS)}")
    channels, dtype = RAW_ENCODINGS[message.encoding]
    dtype = np.dtype(dtype).newbyteorder(">" if message.is_bigendian else "<")
    row_bytes = message.width * channels * dtype.itemsize
    data = np.asarray(message.data, np.uint8)
    if message.step < row_bytes or data.size < message.step * message.height or not row_bytes:
        raise ValueError(
            f"{data.size} bytes for {message.width}x{message.height} {message.encoding}, step {message.step}"
        )
    rows = data[: message.step * message.height].reshape(message.height, message.step)[:, :row_bytes]
    image = np.ascontiguousarray(rows).view(dtype).astype(dtype.newbyteorder("="))
    image = image.reshape(message.height, message.width, channels)
    if message.encoding == "rgb8":
        image = image[..., ::-1]
    return np.ascontiguousarray(image[..., 0] if channels == 1 else image)


def encode(message, msgtype: str) -> tuple[bytes, str, tuple[int, int]]:
    """``(file bytes, suffix, (width, height))`` of an image message; `ValueError` if it cannot be read."""
    if msgtype == RAW:
        ok, buffer = cv2.imencode(".png", decode_raw(message))
        if not ok:
            raise ValueError("PNG encoding failed")
        return buffer.tobytes(), ".png", (message.width, message.height)
    data = np.asarray(message.data, np.uint8).tobytes()
    suffix = next((s for magic, s in SIGNATURES.items() if data.startswith(magic)), None)
    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED) if suffix else None
    if image is None:
        raise ValueError(f"format {message.format!r}: not a decodable JPEG or PNG")
    return data, suffix, (image.shape[1], image.shape[0])


def read_images(
    reader: AnyReader, topic: str, tree: TfTree, frames: tuple[str, str], tolerance_ns: int, camera: Camera, path: Path
) -> Iterator[BagImage]:
    """Every message of ``topic`` in bag order, with effector_in_base at its stamp or the reason it was dropped."""
    for index, (c, record_ns, raw) in enumerate(reader.messages(connections(reader, topic, (RAW, COMPRESSED), path))):
        try:
            message = reader.deserialize(raw, c.msgtype)
        except AnyReaderError as exc:
            yield BagImage(index, record_ns, dropped=f"undecodable message ({exc})")
            continue
        image = BagImage(index, stamp_ns(message.header, record_ns))
        try:
            image.effector_in_base, image.how = tree.lookup(*frames, image.stamp_ns, tolerance_ns)
            image.data, image.suffix, size = encode(message, c.msgtype)
        except TfGap as exc:
            image.dropped = str(exc)
        except ValueError as exc:
            image.dropped = f"undecodable image ({exc})"
        else:
            if size != (camera.width, camera.height):
                image.dropped = f"image is {size[0]}x{size[1]}, camera_info says {camera.width}x{camera.height}"
        if image.dropped:
            image.data = image.effector_in_base = None
        yield image
