"""Results kept once per configuration in the user's cache folder (`spotcal.core.cache`)."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from spotcal.core import cache

SRC = Path(__file__).resolve().parents[2] / "src"


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv("SPOTCAL_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def table():
    rng = np.random.default_rng(3)
    return pd.DataFrame(
        {
            "seed": np.arange(5),
            "strategy": ["planner", "random", "hand", "planner", "random"],
            "error_mm": rng.lognormal(size=5) * 10.0 ** rng.integers(-9, 9, 5),
            "sigma": [0.1, np.nan, 1 / 3, 2e-300, -7.25],
        }
    )


def test_a_second_call_with_the_same_key_reads_exactly_what_the_first_computed(folder):
    calls = []

    def compute():
        calls.append(1)
        return table(), {"noise": {"pixel_px": 0.07634, "third": 1 / 3}, "ok": True}

    first = cache.cached("study", {"seeds": 3}, "spotcal.core.io", compute)
    again = cache.cached("study", {"seeds": 3}, "spotcal.core.io", compute)
    assert len(calls) == 1
    pd.testing.assert_frame_equal(again[0], first[0], check_exact=True)
    assert again[1] == first[1]
    cache.cached("study", {"seeds": 4}, "spotcal.core.io", compute)
    assert len(calls) == 2 and len(list((folder / "study").iterdir())) == 2


def test_off_computes_every_time(monkeypatch):
    monkeypatch.setenv("SPOTCAL_CACHE", "off")
    calls = []
    for _ in range(2):
        cache.cached("study", {}, "spotcal.core.io", lambda: calls.append(1) or (table(), {}))
    assert len(calls) == 2


def test_the_default_folder_is_the_users_cache(monkeypatch, tmp_path):
    monkeypatch.delenv("SPOTCAL_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache.cache_root() == tmp_path / "spotcal"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert cache.cache_root() == Path.home() / ".cache" / "spotcal"


def _digest(src: Path, module: str) -> str:
    code = f"from spotcal.core.cache import source_digest; print(source_digest({module!r}))"
    env = {"PYTHONPATH": str(src), "PATH": "/usr/bin:/bin"}
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout


def test_the_code_digest_follows_imports_and_nothing_else(tmp_path):
    """Editing a module that the computing module imports (here through session.model and
    core.transforms) changes its digest; editing one it does not import leaves it."""
    copy = tmp_path / "src"
    shutil.copytree(SRC / "spotcal", copy / "spotcal", ignore=shutil.ignore_patterns("__pycache__"))
    before = _digest(copy, "spotcal.localise.thesis")
    with open(copy / "spotcal" / "report" / "index.py", "a") as fh:
        fh.write("# an edit the localisation does not import\n")
    assert _digest(copy, "spotcal.localise.thesis") == before
    with open(copy / "spotcal" / "core" / "errors.py", "a") as fh:
        fh.write("# an edit\n")
    assert _digest(copy, "spotcal.localise.thesis") != before
