"""One run at a time per results folder, and a killed run's stale Snakemake lock cleared safely.

Snakemake locks the outputs of a run by their paths as written, so two runs that reach the same
results folder by different paths (a symlink, a relative and an absolute path) both go ahead, and
a run killed with SIGKILL leaves its lock behind until ``snakemake --unlock``. Here the operating
system does the locking (``fcntl.flock``), on files whose locks die with the process:

* the results folder itself (symlinks resolved), exclusive: the Snakefile's ``onstart`` takes it
  for the run's lifetime (`hold_run`); a second run on the same folder, by whatever path, is
  refused. Nothing is written there, so two runs still leave byte-identical results.
* ``.snakemake/spotcal-run.lock`` in the working directory, shared: every run holds it, so that
  ``python -m spotcal.runlock COMMAND`` (the Makefile runs ``snakemake --unlock`` this way) runs
  COMMAND only while no run of this working directory is alive, i.e. only to clear a dead run's lock.
"""

from __future__ import annotations

import fcntl
import os
import subprocess
import sys
from pathlib import Path

WORKDIR_LOCK = Path(".snakemake") / "spotcal-run.lock"
_HELD: list[int] = []  # the lock descriptors of this process's run: closing one releases its lock


class RunLocked(RuntimeError):
    """Another run holds the results folder."""


def lock_results(results_dir) -> int:
    """A descriptor of the results folder holding its exclusive lock (keep it open while the run
    lasts), else `RunLocked`."""
    given = Path(results_dir)
    folder = given.resolve()
    folder.mkdir(parents=True, exist_ok=True)
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        reached = "" if given.absolute() == folder else f" (reached as {given})"
        raise RunLocked(
            f"results folder {folder}{reached} is in use by another spotcal run; wait for it to end "
            "(it holds this lock until it exits, even when killed), or use another results_dir"
        ) from None
    return fd


def hold_run(results_dir) -> None:
    """For the Snakefile's ``onstart``: the results folder's lock and the working directory's
    shared lock, held until this process exits."""
    _HELD.append(lock_results(results_dir))
    WORKDIR_LOCK.parent.mkdir(exist_ok=True)
    shared = os.open(WORKDIR_LOCK, os.O_RDONLY | os.O_CREAT, 0o644)
    fcntl.flock(shared, fcntl.LOCK_SH)  # waits only while `main` runs its (short) command
    _HELD.append(shared)


def main(argv=None) -> int:
    """``python -m spotcal.runlock COMMAND...``: run COMMAND unless a run of this working directory is alive."""
    command = list(sys.argv[1:] if argv is None else argv)
    if not command:
        print("usage: python -m spotcal.runlock COMMAND [ARGS...]", file=sys.stderr)
        return 2
    WORKDIR_LOCK.parent.mkdir(exist_ok=True)
    with open(WORKDIR_LOCK, "a") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            print(f"spotcal: a run of {Path.cwd()} is in progress; not running {' '.join(command)}", file=sys.stderr)
            return 0
        return subprocess.run(command, check=False).returncode


if __name__ == "__main__":
    raise SystemExit(main())
