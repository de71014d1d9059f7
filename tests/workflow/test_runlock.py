"""One run per results folder, and a killed run's lock cleared only when no run is alive (spotcal.runlock)."""

import os
import signal
import subprocess
import sys

import pytest

from spotcal import runlock
from spotcal.runlock import RunLocked, lock_results


def test_a_second_lock_on_the_folder_is_refused_whatever_path_reaches_it(tmp_path):
    (tmp_path / "results").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "results")
    held = lock_results(tmp_path / "results")
    try:
        with pytest.raises(RunLocked) as refused:
            lock_results(tmp_path / "link")
    finally:
        os.close(held)
    reached = f"results folder {tmp_path / 'results'} (reached as {tmp_path / 'link'})"
    assert str(refused.value).startswith(f"{reached} is in use by another spotcal run")
    os.close(lock_results(tmp_path / "link"))  # released with the descriptor
    assert list((tmp_path / "results").iterdir()) == []  # nothing written into the results


def test_the_lock_dies_with_a_killed_run(tmp_path):
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            f"from spotcal.runlock import lock_results; lock_results({str(tmp_path)!r}); print(1); input()",
        ],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
    )
    assert holder.stdout.readline() == b"1\n"  # it holds the lock
    with pytest.raises(RunLocked):
        lock_results(tmp_path)
    holder.send_signal(signal.SIGKILL)
    holder.wait()
    os.close(lock_results(tmp_path))


def test_the_unlock_command_runs_only_when_no_run_of_the_folder_is_alive(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(runlock, "_HELD", [])
    marker = tmp_path / "ran"
    command = [sys.executable, "-c", f"open({str(marker)!r}, 'w')"]
    runlock.hold_run(tmp_path / "results")  # a run of this working directory is going on
    assert runlock.main(command) == 0 and not marker.exists()
    assert "is in progress; not running" in capsys.readouterr().err
    for fd in runlock._HELD:
        os.close(fd)  # the run ends
    assert runlock.main(command) == 0 and marker.exists()
