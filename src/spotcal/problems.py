"""Bad input, recorded rather than raised: ``results/<session>/problems.csv`` and the stage guard.

Every stage runs its work inside `guard`: a `SessionError` becomes a row ``file,row,stage,message``
of the session's problems.csv, one clear line on stderr and exit status `EXIT_BAD_INPUT`, never a
traceback; any other exception (a bug, or an input no check foresaw) becomes a row too, naming
the exception, with its traceback in the rule's log and exit status `EXIT_FAILED`. Either way the
rows found before it are kept and the pipeline goes on with the other sessions
(docs/robustness.md). Checks that belong to no single file (too few poses, degenerate geometry)
live here too.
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

from .core.errors import SessionError
from .core.tables import read_csv_checked, write_csv
from .session.frames import check_frames
from .session.model import Session
from .session.outline import truth_notes

COLUMNS = ["file", "row", "stage", "message"]
STAGES = ("simulate", "detect", "intrinsics", "localise", "calibrate", "plan", "report")  # order of rows in the file
EXIT_BAD_INPUT = 3  # not 1 (a crash) nor 2 (argparse usage error)
EXIT_FAILED = 1  # anything else that stopped a stage, recorded as a problem all the same
MESSAGE_CHARS = 300  # of an unforeseen exception's text in problems.csv (the log has all of it)
MIN_POSES = 4  # thesis §4.1: G_C T is computed "from the 4th pose on" (PnP on the plate centres)

# Frame statuses of frames.csv that are the input's fault rather than an ordinary rejected frame.
BAD_FRAME_STATUSES = {
    "unreadable": "the image cannot be read",
    "wrong_size": "the image size differs from camera width x height in session.yaml",
    "upside_down": "the plate appears upside down (half a turn: the red dot is where the arm pose puts "
    "dot 3; docs/detection.md); mount it as in thesis §4.2, red dot on the right",
}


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


def require_poses(n_usable: int, path, minimum: int = MIN_POSES) -> None:
    """Refuse to calibrate from fewer than ``minimum`` usable poses (``path``: the file to blame)."""
    if n_usable < minimum:
        raise SessionError(path, f"only {n_usable} usable pose(s); calibration needs at least {minimum} (thesis §4.1)")


def require_detected_poses(session: Session, frames_csv) -> None:
    """Before any fitting: poses.csv lists `MIN_POSES` poses, and frames.csv has an ``ok`` frame at as many."""
    require_poses(len(session.poses), session.folder / "poses.csv")
    table = read_csv_checked(frames_csv, ["pose", "status"], "run the detect stage first")
    require_poses(table.loc[table["status"] == "ok", "pose"].nunique(), frames_csv)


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


# Plate-centre geometry for the PnP of thesis §4.1 (docs/robustness.md, "Degenerate geometry").
# The rotation about the worst axis is fixed by the points' rms distance from their best-fit line;
# with ~3 mm centre noise per pose (Fig. 13: ±1 cm in z per frame, averaged over 10 frames)
# and 17 poses, 5 cm gives ≈0.5° and 1 cm ≈2.5°.
WARN_SPREAD_M, REFUSE_SPREAD_M = 0.05, 0.01
WARN_CONDITION, REFUSE_CONDITION = 10.0, 100.0


def geometry_conditioning(points_in_base_m, path="poses.csv") -> tuple[float, str]:
    """(condition number, warning or "") of the plate centres' geometry; refuses degenerate sets.

    The condition number is sqrt(largest / smallest eigenvalue) of the centred points' inertia
    tensor, i.e. of the rigid fit's rotation information: 1 for a well spread set, infinite for
    points on a line. Raises `SessionError` (naming ``path``) when the points are nearly
    collinear, nearly coincide, or are not finite.
    """
    points = np.asarray(points_in_base_m, dtype=float).reshape(-1, 3)
    if not np.isfinite(points).all():
        raise SessionError(path, "plate centres in the base frame are not all finite")
    centred = points - points.mean(axis=0)
    scatter = np.sort(np.linalg.eigvalsh(centred.T @ centred / max(len(points), 1)))[::-1]
    inertia = np.array([scatter[1] + scatter[2], scatter[0] + scatter[2], scatter[0] + scatter[1]])
    weakest_m = float(np.sqrt(max(inertia.min(), 0.0)))  # rms distance from the best-fit line
    condition = float(np.sqrt(inertia.max() / inertia.min())) if inertia.min() > 0 else float("inf")
    what = f"rms distance from their best-fit line {weakest_m * 1000:.1f} mm, condition number {condition:.3g}"
    if weakest_m < REFUSE_SPREAD_M or condition > REFUSE_CONDITION:
        shape = "nearly coincide" if np.sqrt(scatter[0]) < REFUSE_SPREAD_M else "are nearly collinear"
        raise SessionError(
            path, f"the {len(points)} plate centres {shape} ({what}); move the arm to poses off that line"
        )
    if weakest_m < WARN_SPREAD_M or condition > WARN_CONDITION:
        return (
            condition,
            f"warning: plate centres spread little off a line ({what}); the camera rotation will be uncertain",
        )
    return condition, ""


def check_session_input(session: Session, found: Recorder) -> set[int]:
    """Record every frame whose image cannot be used, at its poses.csv row; returns those rows.

    The detect stage calls this on loading: `check_frames` reads only headers and last bytes, so
    it names every bad frame, also those the §4.2 rule never decodes (``not_needed``). Truth files
    that will not be read are noted too (`session.outline.truth_notes`).
    """
    poses_csv = session.folder / "poses.csv"
    bad = check_frames(session)
    for r in bad.itertuples():
        found.add(poses_csv, _frame_message(r.frame, r.file, r.status, r.message), r.row)
    for path, note in truth_notes(session.folder):
        found.add(path, note)
    return set(bad["row"])


def check_detected_frames(session: Session, frames: pd.DataFrame, found: Recorder, named: set[int]) -> None:
    """One problem per frame whose detection status (frames.csv) says the input is at fault.

    Blamed on the frame's poses.csv row (frames.csv is sorted by frame id, poses.csv need not
    be); rows in ``named`` (`check_session_input` already gave their reason) are left out.
    """
    row_of = {int(f): i for i, f in enumerate(session.frames["frame"], start=1)}
    for frame, file, status in zip(frames["frame"], frames["file"], frames["status"]):
        row = row_of[int(frame)]
        if status in BAD_FRAME_STATUSES and row not in named:
            found.add(session.folder / "poses.csv", _frame_message(frame, file, status), row)


def _frame_message(frame, file, status: str, detail: str = "") -> str:
    """What is wrong with a frame in plain words, then its frames.csv status and, where known, why."""
    why = f" ({status}: {detail})" if detail else ""
    return f"frame {frame} ({file}): {BAD_FRAME_STATUSES[status]}{why}"


def check_calibration_geometry(session: Session, centres_in_base_m, frames_csv, found: Recorder) -> None:
    """The calibrate stage's checks of the poses it will use (plate centres in base, metres).

    Too few poses in poses.csv is the session's fault; too few with detected dots, frames.csv's.
    Degenerate geometry raises; weak geometry is recorded as a warning.
    """
    poses_csv = session.folder / "poses.csv"
    require_poses(len(session.poses), poses_csv)
    require_poses(len(centres_in_base_m), frames_csv)
    _, warning = geometry_conditioning(centres_in_base_m, poses_csv)
    if warning:
        found.add(poses_csv, warning)
