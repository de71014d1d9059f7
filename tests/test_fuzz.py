"""Fuzzing (issue 7): whatever the bytes, the loader and the legacy parser load or raise SessionError."""

import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fixtures.small import write_small_session
from spotcal.core.errors import SessionError
from spotcal.session.legacy import KEYS, read_legacy_config
from spotcal.session.load import load_session

FUZZ = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def folder():
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "fuzz"
        write_small_session(path)
        yield path


def loads_or_refuses(call):
    try:
        call()
    except SessionError as exc:
        assert exc.message and str(exc.path) in str(exc)


def load_with(folder, name, data: bytes):
    """Load the session with ``name`` replaced by ``data``, then put the original back."""
    original = (folder / name).read_bytes()
    (folder / name).write_bytes(data)
    try:
        loads_or_refuses(lambda: load_session(folder))
    finally:
        (folder / name).write_bytes(original)


# Text that looks like the real thing, to get past the first checks, mixed with arbitrary text.
number = st.one_of(
    st.integers(-(10**6), 10**6).map(str),
    st.floats(allow_nan=True).map(repr),
    st.sampled_from(["", "nan", "inf", "-0", "1e999", "0x10", "7.0 cm", "1,5", "\x00", "١٢"]),
)
cfg_line = st.one_of(
    st.builds(
        lambda k, v, t: f"{k}={v}{t}",
        st.sampled_from([*KEYS, "foo", "", " a "]),
        number,
        st.sampled_from(["", " cm", " # c", "=3", "\t"]),
    ),
    st.sampled_from(["", "#", "# zażółć", "[section]", "=", "==", "a"]),
    st.text(max_size=20),
)
csv_cell = st.one_of(number, st.sampled_from(["frames/0000.png", "../x.png", "/etc/passwd", "", '"', "a\nb", "q1"]))
csv_row = st.lists(csv_cell, min_size=0, max_size=12).map(",".join)
VALID_HEADER = "frame,pose,file,x,y,z,qx,qy,qz,qw"
csv_header = st.one_of(
    st.just(VALID_HEADER),
    st.just("frame,pose,file,q1,q2,q3,q4,q5,q6"),
    st.lists(
        st.sampled_from(
            ["frame", "pose", "file", "x", "y", "z", "qx", "qy", "qz", "qw", "q1", "q7", "height", "frame"]
        ),
        max_size=12,
    ).map(",".join),
)
yaml_scalar = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(),
    st.floats(),
    st.text(max_size=8),
    st.sampled_from(["spotcal-session/1", "calibration", "static", "irp6p", "irp6ot", "../x.urdf"]),
)
yaml_keys = st.sampled_from(
    [
        "format",
        "kind",
        "camera",
        "plate",
        "robot",
        "detection",
        "capture",
        "width",
        "fx",
        "cx",
        "dist",
        "side",
        "in_effector",
        "urdf",
        "frame",
        "green",
        "red",
        "h",
        "s",
        "min_size",
        "max_pic",
    ]
)
yaml_doc = st.recursive(
    yaml_scalar,
    lambda inner: st.one_of(st.lists(inner, max_size=5), st.dictionaries(yaml_keys, inner, max_size=6)),
    max_leaves=25,
)


@FUZZ
@given(st.lists(cfg_line, max_size=12).map("\n".join))
def test_legacy_parser_on_plausible_lines(folder, text):
    (folder / "fuzz.cfg").write_text(text, encoding="utf-8", errors="replace")
    loads_or_refuses(lambda: read_legacy_config(folder / "fuzz.cfg"))


@FUZZ
@given(st.binary(max_size=300))
def test_legacy_parser_on_bytes(folder, data):
    (folder / "fuzz.cfg").write_bytes(data)
    loads_or_refuses(lambda: read_legacy_config(folder / "fuzz.cfg"))


@FUZZ
@given(st.one_of(st.binary(max_size=300), st.text(max_size=200).map(str.encode)))
def test_loader_on_arbitrary_session_yaml(folder, data):
    load_with(folder, "session.yaml", data)


@FUZZ
@given(yaml_doc)
def test_loader_on_structured_session_yaml(folder, doc):
    if isinstance(doc, dict) and "format" not in doc:
        doc["format"] = "spotcal-session/1"  # get past the version check most of the time
    load_with(folder, "session.yaml", yaml.safe_dump(doc).encode())


def _leaves(doc, path=()):
    if isinstance(doc, dict):
        return [leaf for k, v in doc.items() for leaf in _leaves(v, (*path, k))]
    if isinstance(doc, list):
        return [leaf for i, v in enumerate(doc) for leaf in _leaves(v, (*path, i))]
    return [path]


@FUZZ
@given(st.data())
def test_loader_on_a_valid_session_yaml_with_one_value_changed(folder, data):
    doc = yaml.safe_load((folder / "session.yaml").read_bytes())
    *parents, last = data.draw(st.sampled_from(_leaves(doc)))
    target = doc
    for key in parents:
        target = target[key]
    target[last] = data.draw(st.one_of(yaml_scalar, yaml_doc))
    load_with(folder, "session.yaml", yaml.safe_dump(doc).encode())


@FUZZ
@given(
    st.one_of(
        st.binary(max_size=300),
        st.builds(lambda h, rows: "\n".join([h, *rows]), csv_header, st.lists(csv_row, max_size=6)).map(str.encode),
    )
)
def test_loader_on_arbitrary_poses_csv(folder, data):
    load_with(folder, "poses.csv", data)
