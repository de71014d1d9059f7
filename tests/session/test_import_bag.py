"""``spotcal import-bag`` (issue 16 item 2): a ROS 2 bag, written here with rosbags' own writer, into a
session: images raw or compressed, intrinsics from camera_info, the arm's pose through tf."""

import re

import cv2
import numpy as np
import pytest
from rosbags.rosbag2 import Writer

from fixtures.bags import (
    IMAGE_TOPIC,
    INFO_TOPIC,
    BagWriter,
    T,
    camera_info,
    header,
    raw_image,
    transform_stamped,
    write_lab_bag,
)
from fixtures.small import SMALL_CAMERA
from fixtures.stages import calibrate_session
from spotcal.calibrate.accuracy import true_errors
from spotcal.cli import main
from spotcal.core.errors import SessionError
from spotcal.core.transforms import Transform
from spotcal.problems import EXIT_BAD_INPUT
from spotcal.session.bag import camera_from_info, decode_raw, encode
from spotcal.session.importer import REPORT
from spotcal.session.load import load_session
from spotcal.session.truth import load_truth

SEED = 16  # the session test_import.py imports too: rendered once per run


def import_bag(folder, bag, *extra, image_topic=IMAGE_TOPIC, effector="tool0"):
    args = ["import-bag", str(folder), "--bag", str(bag), "--image-topic", image_topic]
    args += ["--camera-info-topic", INFO_TOPIC, "--base-frame", "base_link", "--effector-frame", effector]
    return main([*args, *extra])


def test_a_bag_with_tf_jitter_and_a_dropped_message_calibrates_to_the_truth_within_3_sigma(make_session, tmp_path):
    lab = make_session("lab", SEED, poses=6, frames=2)
    bag = write_lab_bag(lab, tmp_path / "bag", seed=SEED, drop_image=5)
    folder = tmp_path / "raw" / "lab"
    assert import_bag(folder, bag.path, "--settings", str(lab / "session.yaml")) == 0

    report = (folder / REPORT).read_text()
    assert "dropped: 1 image(s)" in report
    assert re.search(r"image 5 \(stamp [\d.]+ s\): no tf link_3 -> link_6 within 0\.01 s", report), report
    session, simulated = load_session(folder), load_session(lab)
    assert session.camera == simulated.camera  # camera_info's K and D are OpenCV's, unchanged
    kept = [int(name[7:13]) for name in session.frames["file"]]  # frames/000007.png is image 7
    assert kept == [i for i in range(bag.images) if i != bag.dropped_image]
    for got, row in zip(session.effector_in_base, kept):  # base_link -> link_3 -> link_6 -> tool0, jitter and all
        dt_m, da_deg = got.distance_to(simulated.effector_in_base[row])
        assert dt_m < 1e-9 and da_deg < 1e-7
    assert session.frames["pose"].tolist() == simulated.frames["pose"].iloc[kept].tolist()

    calibration = calibrate_session(folder, tmp_path / "results" / "lab")
    found = Transform.from_matrix(calibration["camera_in_base"], "camera", "base")
    errors, sigma = true_errors(found, load_truth(lab)), calibration["uncertainty"]
    assert np.all(np.abs(errors["translation_mm"]) <= 3 * np.asarray(sigma["translation_mm"])), (errors, sigma)
    assert np.all(np.abs(errors["rotation_deg"]) <= 3 * np.asarray(sigma["rotation_deg"])), (errors, sigma)


def image_message(encoding, big_endian=False, pad=3):
    """A 3x4 sensor_msgs/Image with ``pad`` bytes after each row, and the array OpenCV should get."""
    rng = np.random.default_rng(2)
    channels = 1 if encoding.startswith("mono") else 3
    dtype = np.dtype(">u2" if big_endian else "<u2") if encoding == "mono16" else np.dtype(np.uint8)
    pixels = rng.integers(0, 60000 if encoding == "mono16" else 255, (3, 4, channels)).astype(dtype)
    rows = pixels.reshape(3, -1).view(np.uint8)
    data = np.concatenate([rows, np.zeros((3, pad), np.uint8)], axis=1)
    message = T["sensor_msgs/msg/Image"](
        header=header(1.0, "cam"),
        height=3,
        width=4,
        encoding=encoding,
        is_bigendian=int(big_endian),
        step=data.shape[1],
        data=data.ravel(),
    )
    expected = pixels[..., ::-1] if encoding == "rgb8" else pixels
    return message, (expected[..., 0] if channels == 1 else expected).astype(dtype.newbyteorder("="))


@pytest.mark.parametrize("encoding, big_endian", [("rgb8", 0), ("bgr8", 0), ("mono8", 0), ("mono16", 0), ("mono16", 1)])
def test_raw_images_become_opencv_arrays_whatever_the_row_padding_and_byte_order(encoding, big_endian):
    message, expected = image_message(encoding, bool(big_endian))
    assert np.array_equal(decode_raw(message), expected)
    data, suffix, size = encode(message, "sensor_msgs/msg/Image")
    assert suffix == ".png" and size == (4, 3)
    assert np.array_equal(cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED), expected)


def test_compressed_images_are_kept_byte_for_byte_and_broken_ones_refused():
    picture = np.random.default_rng(0).integers(0, 255, (6, 8, 3)).astype(np.uint8)
    for ext, suffix in ((".png", ".png"), (".jpg", ".jpg")):
        data = cv2.imencode(ext, picture)[1].tobytes()
        message = T["sensor_msgs/msg/CompressedImage"](
            header=header(1.0, "cam"), format=ext[1:], data=np.frombuffer(data, np.uint8)
        )
        assert encode(message, "sensor_msgs/msg/CompressedImage") == (data, suffix, (8, 6))
    broken = T["sensor_msgs/msg/CompressedImage"](
        header=header(1.0, "cam"), format="jpeg", data=np.frombuffer(data[:40], np.uint8)
    )
    with pytest.raises(ValueError, match="not a decodable JPEG or PNG"):
        encode(broken, "sensor_msgs/msg/CompressedImage")
    with pytest.raises(ValueError, match="encoding 'yuv422'"):
        decode_raw(
            T["sensor_msgs/msg/Image"](
                header=header(1.0, "c"),
                height=1,
                width=1,
                encoding="yuv422",
                is_bigendian=0,
                step=2,
                data=np.zeros(2, np.uint8),
            )
        )


def test_camera_info_is_the_session_camera_and_lens_models_spotcal_cannot_represent_are_refused():
    assert camera_from_info(camera_info(1.0, SMALL_CAMERA), "bag", INFO_TOPIC) == SMALL_CAMERA
    eight = [*SMALL_CAMERA.dist, 0, 0, 0]
    assert (
        camera_from_info(camera_info(1.0, SMALL_CAMERA, "rational_polynomial", eight), "bag", INFO_TOPIC)
        == SMALL_CAMERA
    )
    for model, d in (("rational_polynomial", [*SMALL_CAMERA.dist, 0.1, 0, 0]), ("equidistant", [0.1, 0, 0, 0])):
        with pytest.raises(SessionError, match="lens model"):
            camera_from_info(camera_info(1.0, SMALL_CAMERA, model, d), "bag", INFO_TOPIC)
    skewed = camera_info(1.0, SMALL_CAMERA)
    skewed.k[1] = 0.5
    with pytest.raises(SessionError, match="skew"):
        camera_from_info(skewed, "bag", INFO_TOPIC)


def write_small_bag(path, images=4):
    """Compressed PNG images of the small camera, tf base_link -> tool0 at each image, one pose each."""
    rng = np.random.default_rng(4)
    with Writer(path, version=9) as writer:
        bag = BagWriter(writer)
        for i in range(images):
            t = 10.0 + i
            pose = np.eye(4)
            pose[:3, 3] = rng.uniform(-1, 1, 3)
            png = cv2.imencode(".png", np.full((SMALL_CAMERA.height, SMALL_CAMERA.width, 3), 30 * i, np.uint8))[1]
            bag.tf(t, transform_stamped(t, "base_link", "tool0", pose))
            bag.write(INFO_TOPIC, t, camera_info(t, SMALL_CAMERA))
            bag.write(
                "/camera/compressed",
                t,
                T["sensor_msgs/msg/CompressedImage"](header=header(t, "c"), format="png", data=png.ravel()),
            )
            bag.write("/camera/raw", t, raw_image(t, np.zeros((SMALL_CAMERA.height, 8, 3), np.uint8)))
    return path


def test_a_compressed_image_topic_without_settings_gives_the_camera_of_camera_info_and_the_thesis_plate(tmp_path):
    bag = write_small_bag(tmp_path / "bag")
    assert import_bag(tmp_path / "raw" / "s", bag, image_topic="/camera/compressed") == 0
    session = load_session(tmp_path / "raw" / "s")
    assert session.camera == SMALL_CAMERA and session.plate.side_m == 0.07
    assert session.frames["file"].tolist() == [f"frames/{i:06d}.png" for i in range(4)]
    assert session.poses == [0, 1, 2, 3]


BAD_BAGS = {
    "no such topic": (
        {"image_topic": "/nope"},
        "no topic '/nope'; the bag has /camera/camera_info, /camera/compressed",
    ),
    "a topic of another type": ({"image_topic": INFO_TOPIC}, "carries sensor_msgs/msg/CameraInfo, expected"),
    "a frame not in tf": ({"effector": "flange"}, "'flange' is not in the tf tree; its frames are base_link, tool0"),
    "images of another size": ({"image_topic": "/camera/raw"}, "no image of /camera/raw could be used: image 0"),
}


@pytest.mark.parametrize("case", BAD_BAGS, ids=list(BAD_BAGS))
def test_bad_bags_are_named_without_a_traceback_and_leave_nothing_behind(tmp_path, capsys, case):
    options, message = BAD_BAGS[case]
    bag = write_small_bag(tmp_path / "bag")
    assert import_bag(tmp_path / "raw" / "s", bag, **{"image_topic": "/camera/compressed", **options}) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert f"{bag}: " in err and message in err and "Traceback" not in err, err
    assert not any((tmp_path / "raw").iterdir())
