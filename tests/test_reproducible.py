"""Nothing lost, same bytes every run (issue 7 items 2-3), on the stage entry points the workflow calls.

The Snakemake end-to-end run (tests/test_workflow.py) goes through the same functions; here they
run directly so that the whole chain stays fast.
"""

import shutil
from pathlib import Path

import pytest

from fixtures.files import snapshot
from fixtures.stages import calibrate_session
from spotcal.core import io
from spotcal.paths import rule_files
from spotcal.thesis.stage import thesis_analysis

DATA_SUFFIXES = (".csv", ".json", ".yaml", ".txt")


def run_stages(session: Path, out: Path) -> None:
    calibrate_session(session, out, bootstrap=10)
    thesis_analysis(**rule_files("thesis_calibration", session, out))


def data_files(folder: Path) -> dict:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.suffix in DATA_SUFFIXES
    }


@pytest.fixture(scope="module")
def session(make_session, tmp_path_factory):
    """A private copy of a small simulated lab session (6 poses x 2 frames)."""
    copy = tmp_path_factory.mktemp("raw") / "lab"
    shutil.copytree(make_session("lab", 7, poses=6, frames=2), copy)
    return copy


@pytest.fixture(scope="module")
def first_run(session, tmp_path_factory):
    before = snapshot(session)
    out = tmp_path_factory.mktemp("first") / "lab"
    run_stages(session, out)
    return before, out


def test_the_analysis_never_writes_into_the_raw_session(session, first_run):
    before, _ = first_run
    assert snapshot(session) == before


def test_same_inputs_give_byte_identical_csv_and_json(session, first_run, tmp_path):
    _, out = first_run
    run_stages(session, tmp_path / "lab")
    first, second = data_files(out), data_files(tmp_path / "lab")
    assert {"frames.csv", "positions.csv", "calibration.json", "incremental.csv", "problems.csv"} <= set(first)
    assert set(first) == set(second)
    assert [name for name in first if first[name] != second[name]] == []


@pytest.mark.parametrize("at", [2, 6, 8])  # in detect, in localise, in calibrate
def test_a_run_interrupted_between_writes_finishes_with_the_same_results(session, first_run, tmp_path, monkeypatch, at):
    _, out = first_run
    writes, real = [], io.write_text

    def dies_on_a_write(path, text):
        writes.append(Path(path).name)
        if len(writes) == at:
            raise KeyboardInterrupt(path)  # the user presses Ctrl-C half-way through the stages
        return real(path, text)

    monkeypatch.setattr(io, "write_text", dies_on_a_write)
    with pytest.raises(KeyboardInterrupt):
        run_stages(session, tmp_path / "lab")
    monkeypatch.setattr(io, "write_text", real)
    assert not [p for p in (tmp_path / "lab").rglob("*") if ".part" in p.name]  # no half-written file left
    run_stages(session, tmp_path / "lab")
    assert data_files(tmp_path / "lab") == data_files(out)
