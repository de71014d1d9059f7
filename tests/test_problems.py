"""problems.csv and the stage guard (issue 7); the stages' checks are tested in tests/<stage>/test_checks.py."""

import logging
import subprocess
import sys

import pytest

from spotcal.core.errors import SessionError
from spotcal.problems import (
    EXIT_BAD_INPUT,
    EXIT_FAILED,
    Problem,
    guard,
    read_problems,
    record_problems,
    summary,
)


def test_any_other_exception_is_a_row_too_with_the_rows_found_before_and_its_traceback_logged(
    tmp_path, capsys, monkeypatch
):
    """Issue 15: a stage that fails for a reason no check foresaw loses neither the session nor its problems."""
    csv, log = tmp_path / "results" / "s" / "problems.csv", tmp_path / "logs" / "detect_dots.log"
    log.parent.mkdir()
    handler = logging.FileHandler(log)
    monkeypatch.setattr(logging.getLogger(), "handlers", [handler])  # the rule's log, as spotcal.rule.run sets it
    with pytest.raises(SystemExit) as stop:
        with guard("detect", csv, session="s") as found:
            found.add(tmp_path / "poses.csv", "frame 2: the image cannot be read", 3)
            raise KeyError("['ok'] not in index")  # as the detect plot of issue 15 did
    handler.close()
    assert stop.value.code == EXIT_FAILED
    first, failure = read_problems(csv)
    assert first == Problem((tmp_path / "poses.csv").as_posix(), 3, "detect", "frame 2: the image cannot be read")
    assert (failure.file, failure.row, failure.stage) == (log.as_posix(), None, "detect")
    assert failure.message == (
        "failed: KeyError: \"['ok'] not in index\" (a bug, or input no check foresaw; the traceback is in this log)"
    )
    assert "Traceback (most recent call last)" in log.read_text() and "KeyError" in log.read_text()
    assert "Traceback" not in capsys.readouterr().err


def test_a_stop_is_not_a_problem(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        with guard("detect", tmp_path / "problems.csv"):
            raise KeyboardInterrupt
    assert not (tmp_path / "problems.csv").exists()


def test_guard_turns_a_session_error_into_a_row_a_message_and_an_exit_status(tmp_path, capsys):
    csv = tmp_path / "results" / "s" / "problems.csv"
    with pytest.raises(SystemExit) as stop:
        with guard("detect", csv, session="s"):
            raise SessionError(tmp_path / "poses.csv", "duplicate frame id 3", 4)
    assert stop.value.code == EXIT_BAD_INPUT
    assert read_problems(csv) == [Problem((tmp_path / "poses.csv").as_posix(), 4, "detect", "duplicate frame id 3")]
    err = capsys.readouterr().err
    assert "spotcal detect: session 's': bad input:" in err and "row 4: duplicate frame id 3" in err


def test_a_clean_step_leaves_a_header_only_file_and_clears_its_old_rows(tmp_path):
    csv = tmp_path / "problems.csv"
    _calibrate_step(csv, "old")
    assert read_problems(csv)[0].message == "old"
    _calibrate_step(csv, "")
    assert csv.read_text() == "file,row,stage,message\n"


def test_non_fatal_problems_are_kept_and_stages_stay_in_pipeline_order(tmp_path):
    csv = tmp_path / "s" / "problems.csv"
    with guard("calibrate", csv) as found:
        found.add("data/raw/s/poses.csv", "warning: little spread")
    with guard("detect", csv) as found:
        found.add("data/raw/s/poses.csv", "frame 7: unreadable", 8)
    first = csv.read_bytes()
    with guard("detect", csv) as found:  # rerunning a stage gives the same file
        found.add("data/raw/s/poses.csv", "frame 7: unreadable", 8)
    assert csv.read_bytes() == first
    assert [p.stage for p in read_problems(csv)] == ["detect", "calibrate"]
    assert summary(tmp_path, ["other", "s"]).splitlines() == [
        "session s: 2 problem(s)",
        "  [detect] data/raw/s/poses.csv, row 8: frame 7: unreadable",
        "  [calibrate] data/raw/s/poses.csv: warning: little spread",
    ]


def test_guard_in_a_script_exits_cleanly_without_a_traceback(tmp_path):
    script = (
        "from spotcal.problems import guard\nfrom spotcal.session.load import load_session\n"
        f"with guard('detect', {str(tmp_path / 'p.csv')!r}, 'nosuch'):\n"
        f"    load_session({str(tmp_path / 'nosuch')!r})\n"
    )
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert run.returncode == EXIT_BAD_INPUT
    assert "Traceback" not in run.stderr and "session.yaml: file not found" in run.stderr


def _calibrate_step(csv, message):
    with guard("calibrate", csv) as found:
        if message:
            found.add("poses.csv", message)


def _figures_step(csv):
    with guard("calibrate", csv):
        pass


def test_a_later_step_of_the_same_stage_keeps_an_earlier_steps_rows(tmp_path):
    csv = tmp_path / "problems.csv"
    _calibrate_step(csv, "warning: little spread")
    _figures_step(csv)
    assert [p.message for p in read_problems(csv)] == ["warning: little spread"]
    _calibrate_step(csv, "")  # the input was fixed and the step rerun
    assert read_problems(csv) == []


def test_steps_recording_at_once_lose_nothing(tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    csv = tmp_path / "problems.csv"
    with ThreadPoolExecutor(8) as pool:
        list(
            pool.map(
                lambda i: record_problems(csv, "detect", [Problem("f", i, "detect", "m")], step=f"s{i}"), range(16)
            )
        )
    assert sorted(p.row for p in read_problems(csv)) == list(range(16))


def test_two_scripts_of_one_stage_keep_each_others_rows(tmp_path):
    script = "tmpab12_x.localise_figures.py"  # as Snakemake names the copy it runs
    csv = tmp_path / "problems.csv"
    record_problems(csv, "localise", [Problem("f", 1, "localise", "from the other script")], step="other")
    (tmp_path / script).write_text(
        f"from spotcal.problems import guard\nwith guard('localise', {str(csv)!r}):\n    pass\n"
    )
    subprocess.run([sys.executable, str(tmp_path / script)], check=True, timeout=60)
    assert [p.message for p in read_problems(csv)] == ["from the other script"]
    assert (tmp_path / ".problems" / f"localise.{script.split('.')[-2]}.csv").is_file()


@pytest.mark.parametrize(
    "filename, step",
    [
        ("workflow/scripts/localise_dots.py", "localise_dots"),
        (".snakemake/scripts/tmpk2_x.detect.py", "detect"),
        ("<string>", "localise"),
    ],
)
def test_a_scripts_top_level_step_is_named_after_the_script(filename, step):
    from spotcal.problems import _calling_step

    assert _calling_step(compile("", filename, "exec"), "localise") == step
