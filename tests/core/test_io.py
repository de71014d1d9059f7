"""spotcal.core.io: atomic replacement and byte-stable formatting."""

import json
import os
import threading
import time

import numpy as np
import pytest

from spotcal.core import io
from spotcal.core.errors import SessionError


def test_interrupted_write_leaves_the_old_file_and_no_debris(tmp_path):
    target = tmp_path / "calibration.json"
    io.write_json(target, {"a": 1})
    before = target.read_bytes()
    with pytest.raises(KeyboardInterrupt):
        with io.atomic_path(target) as tmp:
            tmp.write_text("{half")
            raise KeyboardInterrupt
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["calibration.json"]


def test_temporary_path_keeps_the_suffix_for_format_sniffing_writers(tmp_path):
    with io.atomic_path(tmp_path / "plots" / "fig.png") as tmp:
        assert tmp.suffix == ".png" and tmp.parent == tmp_path / "plots"
        tmp.write_bytes(b"png")
    assert (tmp_path / "plots" / "fig.png").read_bytes() == b"png"


def test_json_is_sorted_fixed_precision_and_strict(tmp_path):
    data = {"z": np.float64(1 / 3), "a": [np.nan, np.int64(3), np.inf], "m": np.eye(2), "t": (1.5,)}
    text = io.write_json(tmp_path / "a.json", data).read_text()
    assert list(json.loads(text)) == ["a", "m", "t", "z"]
    assert json.loads(text)["a"] == [None, 3, None]
    assert "0.3333333333," not in text and "0.3333333333\n" in text
    assert "NaN" not in text and "\r" not in text


def test_same_data_same_bytes_whatever_the_numeric_type(tmp_path):
    a = io.write_yaml(tmp_path / "a.yaml", {"x": np.float32(0.5), "n": np.int32(2), "k": [1.0, 2.0]})
    b = io.write_yaml(tmp_path / "b.yaml", {"k": np.array([1.0, 2.0]), "n": 2, "x": 0.5})
    assert a.read_bytes() == b.read_bytes()


def test_written_files_get_the_usual_permissions_not_mkstemp_private_ones(tmp_path):
    old = os.umask(0o022)
    try:
        mode = io.write_text(tmp_path / "a.txt", "x\n").stat().st_mode
    finally:
        os.umask(old)
    assert mode & 0o777 == 0o644


def test_bad_json_is_reported_with_its_line(tmp_path):
    path = tmp_path / "calibration.json"
    with pytest.raises(SessionError, match=r"calibration\.json: file not found$"):
        io.read_json(path)
    path.write_text('{\n  "a": 1,\n}\n')
    with pytest.raises(SessionError, match=r"calibration\.json, row 3: not valid JSON"):
        io.read_json(path)
    io.write_json(path, {"a": [1.5, None]})
    assert io.read_json(path) == {"a": [1.5, None]}


def test_saved_figures_are_byte_stable_and_closed(tmp_path):
    import matplotlib.pyplot as plt

    from spotcal.core.figures import save_figure

    for name in ("a.png", "b.png"):
        fig, ax = plt.subplots()
        ax.plot([0, 1], [1, 0])
        save_figure(fig, tmp_path / "plots" / name)
        assert not plt.fignum_exists(fig.number)
    assert (tmp_path / "plots" / "a.png").read_bytes() == (tmp_path / "plots" / "b.png").read_bytes()
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == ["a.png", "b.png"]


def _finishes(call, seconds: float = 10.0):
    """``call()``'s result or the exception it raised, from a thread: a call that blocks (opening
    a FIFO nobody writes to) fails the test instead of hanging the suite."""
    out = {}

    def target():
        try:
            out["value"] = call()
        except Exception as exc:  # the test looks at it
            out["value"] = exc

    worker = threading.Thread(target=target, daemon=True)
    worker.start()
    worker.join(seconds)
    assert not worker.is_alive(), "blocked"
    return out["value"]


def test_a_fifo_or_a_folder_is_refused_without_opening_it(tmp_path):
    os.mkfifo(tmp_path / "session.yaml")
    refused = _finishes(lambda: io.read_yaml(tmp_path / "session.yaml"))
    assert isinstance(refused, SessionError) and refused.message == "is a FIFO, not a regular file"
    refused = _finishes(lambda: io.read_regular(tmp_path))
    assert isinstance(refused, SessionError) and refused.message == "is a folder, not a regular file"


def test_a_file_over_its_size_limit_is_refused_naming_the_limit(tmp_path):
    (tmp_path / "big.yaml").write_text("a: 12345678\n")
    with pytest.raises(SessionError, match=r"^.*: 12 bytes, more than the 8 bytes this file may have"):
        io.read_yaml(tmp_path / "big.yaml", max_bytes=8)
    assert io.read_yaml(tmp_path / "big.yaml", max_bytes=12) == {"a": 12345678}


def test_an_alias_bomb_is_refused_fast_and_plain_aliases_still_load(tmp_path):
    """521 bytes of nine nested levels of nine aliases expand to 9**9 values (issue 15)."""
    bomb = ["a: &a [" + ", ".join(['"lol"'] * 9) + "]"]
    bomb += [f"{n}: &{n} [" + ", ".join([f"*{p}"] * 9) + "]" for p, n in zip("abcdefgh", "bcdefghi")]
    (tmp_path / "bomb.yaml").write_text("\n".join(bomb) + "\n")
    started = time.perf_counter()
    with pytest.raises(SessionError, match=r"more than 1000 values once its YAML aliases are expanded"):
        io.read_yaml(tmp_path / "bomb.yaml", max_values=1000)
    with pytest.raises(SessionError, match=r"more than 1000000 values"):
        io.read_yaml(tmp_path / "bomb.yaml")
    assert time.perf_counter() - started < 1
    (tmp_path / "loop.yaml").write_text("a: &a [1, *a]\n")
    with pytest.raises(SessionError, match=r"aliases are expanded"):
        io.read_yaml(tmp_path / "loop.yaml")
    (tmp_path / "ok.yaml").write_text("green: &g {h: [60, 120]}\nred: *g\n")
    # the document, 2 keys, and twice the aliased mapping: itself, its key, the list and 2 numbers: 13 values
    assert io.read_yaml(tmp_path / "ok.yaml", max_values=13) == {"green": {"h": [60, 120]}, "red": {"h": [60, 120]}}
    with pytest.raises(SessionError):
        io.read_yaml(tmp_path / "ok.yaml", max_values=12)
