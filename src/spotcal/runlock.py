"""One run at a time per results folder, and a killed run's stale Snakemake lock cleared safely.

Snakemake locks the outputs of a run by their paths as written, so two runs that reach the same
results folder by different paths (a symlink, a relative and an absolute path) both go ahead, and
a run killed with SIGKILL leaves its lock behind until ``snakemake --unlock``. Here the operating
system does the locking (``fcntl.flock``), on files whose locks die with the process:

* ``<results, resolved>/.spotcal-run.lock``, exclusive: the Snakefile's ``onstart`` takes it for
  the run's lifetime (`hold_run`); a second run on the same folder, by whatever path, is refused
  with a message saying which run holds it.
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

RESULTS_LOCK = ".spotcal-run.lock"
WORKDIR_LOCK = Path(".snakemake") / "spotcal-run.lock"
_HELD: list = []  # the open lock files of this process's run: closing one releases its lock


class RunLocked(RuntimeError):
    """Another run holds the results folder."""


def lock_results(results_dir):
    """The results folder's lock, taken (an open file: keep it open while the run lasts), else
    `RunLocked` naming the run that holds it."""
    given = Path(results_dir)
    folder = given.resolve()
    folder.mkdir(parents=True, exist_ok=True)
    handle = open(folder / RESULTS_LOCK, "a+")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.seek(0)
        holder = handle.read().strip() or "another process"
        handle.close()
        reached = "" if given.absolute() == folder else f" (reached as {given})"
        raise RunLocked(
            f"results folder {folder}{reached} is in use by {holder}; wait for that run to end "
            "(it holds this lock until it exits, even when killed), or use another results_dir"
        ) from None
    handle.seek(0)
    handle.truncate()
    handle.write(f"spotcal run pid {os.getpid()} in {Path.cwd()}\n")
    handle.flush()
    return handle


def hold_run(results_dir) -> None:
    """For the Snakefile's ``onstart``: the results folder's lock and the working directory's
    shared lock, held until this process exits."""
    _HELD.append(lock_results(results_dir))
    WORKDIR_LOCK.parent.mkdir(exist_ok=True)
    shared = open(WORKDIR_LOCK, "a")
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
