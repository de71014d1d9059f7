"""Bad input, recorded rather than raised: ``results/<session>/problems.csv`` and the stage guard.

Every stage runs its work inside `guard`: a `SessionError` becomes a row ``file,row,stage,message``
of the session's problems.csv, one clear line on stderr and exit status `EXIT_BAD_INPUT`, never a
traceback; any other exception (a bug, or an input no check foresaw) becomes a row too, naming
the exception, with its traceback in the rule's log and exit status `EXIT_FAILED`. Either way the
rows found before it are kept and the pipeline goes on with the other sessions
(docs/robustness.md). The exit statuses are `spotcal.core.errors`'s (re-exported here); the
checks themselves live with the stage that makes them (`detect.checks`, `calibrate.checks`).
"""

from __future__ import annotations

import contextlib
import fcntl
import logging
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .core.errors import EXIT_BAD_INPUT, EXIT_FAILED, SessionError
from .core.tables import write_csv

COLUMNS = ["file", "row", "stage", "message"]
STAGES = ("simulate", "detect", "intrinsics", "localise", "calibrate", "plan", "report")  # order of rows in the file
MESSAGE_CHARS = 300  # of an unforeseen exception's text in problems.csv (the log has all of it)


@dataclass(frozen=True)
class Problem:
    file: str
    row: int | None
    stage: str
    message: str

    @classmethod
    def from_error(cls, exc: SessionError, stage: str) -> "Problem":
        return cls(_display_path(exc.path), exc.row, stage, exc.message)


def _display_path(path) -> str:
    """Relative to the working directory when inside it, so reruns elsewhere give the same bytes."""
    path = Path(path)
    try:
        return path.resolve().relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return path.as_posix()


def read_problems(path) -> list[Problem]:
    path = Path(path)
    if not path.exists():
        return []
    table = pd.read_csv(path, dtype={"file": str, "stage": str, "message": str}, keep_default_na=False)
    rows = pd.to_numeric(table["row"], errors="coerce")
    return [
        Problem(f, None if np.isnan(r) else int(r), s, m)
        for f, r, s, m in zip(table["file"], rows, table["stage"], table["message"])
    ]


def record_problems(path, stage: str, problems: list[Problem], step: str | None = None) -> Path:
    """Replace the rows of (``stage``, ``step``) in problems.csv by ``problems``.

    Each step keeps its rows in ``.problems/<stage>.<step>.csv`` beside problems.csv, which is
    rebuilt from all of them (header only when there are none) under a lock, so that steps of
    one session may run in parallel. Rows are ordered by stage (`STAGES`), step, then as
    reported, so that rerunning a step leaves the file byte-identical.
    """
    path, step = Path(path), step or stage
    if not re.fullmatch(r"[A-Za-z0-9_-]+", f"{stage}{step}"):
        raise ValueError(f"stage {stage!r} and step {step!r} must be letters, digits, '_' or '-'")
    steps = path.parent / ".problems"
    steps.mkdir(parents=True, exist_ok=True)
    with open(steps / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        write_csv(steps / f"{stage}.{step}.csv", _table(problems))
        rank = {name: i for i, name in enumerate(STAGES)}
        parts = sorted(steps.glob("*.csv"), key=lambda p: (rank.get(p.name.split(".")[0], len(STAGES)), p.name))
        return write_csv(path, _table([row for part in parts for row in read_problems(part)]))


def _table(problems: list[Problem]) -> pd.DataFrame:
    table = pd.DataFrame([[p.file, p.row, p.stage, p.message] for p in problems], columns=COLUMNS)
    table["row"] = table["row"].astype("Int64")
    return table


class Recorder:
    """What a guarded stage found: ``add`` problems that do not stop it (warnings, bad frames)."""

    def __init__(self, stage: str):
        self.stage, self.problems = stage, []

    def add(self, file, message: str, row: int | None = None) -> None:
        self.problems.append(Problem(_display_path(file), row, self.stage, message))

    def add_error(self, exc: SessionError) -> None:
        self.problems.append(Problem.from_error(exc, self.stage))


def guard(stage: str, problems_csv, session: str = "", step: str | None = None):
    """Run a step of a stage: any exception it raises is recorded in problems.csv and said on stderr
    in one line; the stage then exits (`EXIT_BAD_INPUT` for a `SessionError`, else `EXIT_FAILED`,
    with the traceback logged: the rule's log under Snakemake).

    Problems added to the yielded `Recorder` are written either way, replacing what the same
    step recorded last time, so problems.csv always describes the latest run of every step.
    ``step`` tells apart several guarded steps of one stage; by default it is the name of the
    calling function, or at a script's top level the script's name.
    """
    return _guarded(stage, problems_csv, session, step or _calling_step(sys._getframe(1).f_code, stage))


def _calling_step(code, stage: str) -> str:
    if not code.co_name.startswith("<"):
        return code.co_name
    # Snakemake runs a `script:` as .snakemake/scripts/tmpXXXX.<name>.py
    parts = Path(code.co_filename).name.split(".")
    return parts[-2] if len(parts) >= 2 and re.fullmatch(r"[A-Za-z0-9_-]+", parts[-2]) else stage


@contextlib.contextmanager
def _guarded(stage: str, problems_csv, session: str, step: str):
    recorder = Recorder(stage)
    label = f" session {session!r}:" if session else ""
    try:
        yield recorder
    except SessionError as exc:
        recorder.add_error(exc)
        record_problems(problems_csv, stage, recorder.problems, step)
        print(f"spotcal {stage}:{label} bad input: {exc} (recorded in {problems_csv})", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT) from None
    except Exception as exc:  # not BaseException: KeyboardInterrupt and SystemExit are stops, not problems
        logging.getLogger("spotcal").exception("%s (%s) failed", step, stage)
        log = _log_file()
        where = "this log" if log else "the traceback above"
        message = f"failed: {describe(exc)} (a bug, or input no check foresaw; the traceback is in {where})"
        recorder.add(log or Path(problems_csv).parent, message)
        record_problems(problems_csv, stage, recorder.problems, step)
        print(f"spotcal {stage}:{label} {message} (recorded in {problems_csv})", file=sys.stderr)
        raise SystemExit(EXIT_FAILED) from None
    record_problems(problems_csv, stage, recorder.problems, step)


def _log_file() -> str | None:
    """The file logging writes to (a rule's log, set up by `spotcal.rule.run`), if any."""
    handlers = [h for h in logging.getLogger().handlers if isinstance(h, logging.FileHandler)]
    return handlers[0].baseFilename if handlers else None


def describe(exc: BaseException) -> str:
    """An exception in one line: its type and the first line of its text, cut at `MESSAGE_CHARS`."""
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    text = f"{type(exc).__name__}: {lines[0]}" if lines else type(exc).__name__
    return text if len(text) <= MESSAGE_CHARS else text[: MESSAGE_CHARS - 3] + "..."


def summary(results_dir, sessions) -> str:
    """One paragraph per session that has problems; the pipeline prints it at the end of a run."""
    parts = []
    for name in sessions:
        problems = read_problems(Path(results_dir) / name / "problems.csv")
        if problems:
            rows = [
                f"  [{p.stage}] {p.file}" + (f", row {p.row}" if p.row is not None else "") + f": {p.message}"
                for p in problems
            ]
            parts.append(f"session {name}: {len(problems)} problem(s)\n" + "\n".join(rows))
    return "\n".join(parts)
