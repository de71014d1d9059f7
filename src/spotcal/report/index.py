"""results/index.html: every session with its headline numbers and figure, linking its report; a
session without a current report says why (the stage it failed at and its problems, or not run yet)."""

from __future__ import annotations

from dataclasses import dataclass
from urllib.parse import quote

from ..core import io
from ..core.errors import SessionError
from ..problems import Problem, read_problems
from .results import NOT_AVAILABLE, SessionResults, escape, fmt, headline, manifest_paths, manifests

_INDEX_COLUMNS = [
    ("kind", "kind"),
    ("frames_ok", "frames used"),
    ("frames_rejected", "frames rejected"),
    ("camera_pose", "answer"),
    ("camera_position_m", "camera position (m)"),
    ("rotation_deg", "camera roll, pitch, yaw (deg)"),
    ("sigma_translation_mm", "1σ x, y, z (mm)"),
    ("sigma_rotation_deg", "1σ angles (deg)"),
    ("loo_px", "held-out poses: median, p95 (px)"),
    ("loo_mm", "held-out poses: median, p95 (mm)"),
    ("err_tot_mm", "err_tot (mm)"),
    ("poses_rejected", "poses rejected"),
    ("dot_search_mm", "dot search Δp: median, max (mm)"),
    ("warnings", "warnings (calibration.json)"),
]
THUMBNAIL_PX = 320
NO_SESSIONS = (
    "No session yet: put each in a folder of its own under the raw folder (data/raw/, docs/session-format.md) "
    "and run <code>make report</code> again, or run <code>make demo</code> for the thesis's experiments "
    "on the digital twin."
)
_STYLE = (
    "body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
    f"td,th{{border:1px solid #bbb;padding:4px 8px;vertical-align:top}}img{{width:{THUMBNAIL_PX}px}}"
)


_CALIBRATION_ONLY = {
    "camera_pose",
    "camera_position_m",
    "loo_px",
    "loo_mm",
    "rotation_deg",
    "sigma_translation_mm",
    "sigma_rotation_deg",
    "err_tot_mm",
    "poses_rejected",
    "warnings",
}


# The figures that show a session's answer, best first: a calibration's held-out validation
# (calibrate.figures.add_validation), a static session's dot search (the thesis's Table 2).
ANSWER_FIGURES = ("plots/validation_per_pose.png", "plots/table2_dot_search.png")
ADVICE = {"plan"}  # the planner's next poses: advice for the next session, not this one's result


def _cell(h: dict, key: str) -> str:
    """A column that does not apply to the session reads "—": a static session has no calibration of
    its own, and only a static session that names one has a dot search."""
    not_applicable = key == "dot_search_mm" or (key in _CALIBRATION_ONLY and h["kind"] == "static")
    if h[key] is None and not_applicable:
        return "—"
    return warnings_cell(h[key]) if key == "warnings" else fmt(h[key])


def warnings_cell(warnings: list[str] | None) -> str:
    """ "none", or a mark with how many there are and the first (the cause, where one was found)."""
    if warnings is None:
        return NOT_AVAILABLE
    return f"⚠ {len(warnings)}: {warnings[0]}" if warnings else "none"


def headline_figure(s: SessionResults) -> dict | None:
    """The manifest entry of the figure that shows the session's answer (`ANSWER_FIGURES`), else
    the calibration's first figure, else the first figure of the latest stage that has one, the
    planner's advice only when nothing else."""

    def rank(stage: str, entry: dict) -> int:
        if entry["file"] in ANSWER_FIGURES:
            return ANSWER_FIGURES.index(entry["file"])
        return len(ANSWER_FIGURES) + (stage != "calibrate") + (stage in ADVICE)

    shown = [
        (rank(stage, entry), entry)
        for stage, entries in reversed(manifests(s.results_dir))
        for entry in entries
        if (s.results_dir / entry["file"]).is_file()
    ]
    return min(shown, key=lambda found: found[0])[1] if shown else None


@dataclass
class SessionState:
    """What the index says of a session: ``failed`` (the stage) with its problems, else whether it has a report."""

    failed: str | None
    problems: list[Problem]
    has_report: bool
    has_results: bool


def session_state(s: SessionResults) -> SessionState:
    """A session failed at the first stage in problems.csv that has not written its manifest: a stage
    that stops on bad input writes none, one that only warned does. A report.html left from an
    earlier run does not hide a failure of this one."""
    problems = read_problems(s.results_dir / "problems.csv")
    finished = manifest_paths(s.results_dir)
    failed = next((p.stage for p in problems if p.stage not in finished), None)
    return SessionState(failed, problems, (s.results_dir / "report.html").is_file(), bool(problems or finished))


def problems_html(problems: list[Problem]) -> str:
    """The problems as a list: stage, file, row and message, all escaped."""
    items = "".join(
        f"<li>[{escape(p.stage)}] <code>{escape(p.file)}</code>"
        f"{'' if p.row is None else f', row {p.row}'}: {escape(p.message)}</li>"
        for p in problems
    )
    return f"<ul>{items}</ul>"


def _index_row(s: SessionResults) -> str:
    state = session_state(s)
    link = f'<a href="{escape(quote(f"{s.name}/report.html"))}">'
    if state.failed:
        older = f" ({link}previous report</a>)" if state.has_report else ""
        return (
            f'<tr><td>{escape(s.name)}</td><td colspan="{len(_INDEX_COLUMNS) + 1}">'
            f"no report: failed at {escape(state.failed)}{older}{problems_html(state.problems)}</td></tr>"
        )
    if state.has_report:
        name = f"{link}{escape(s.name)}</a>"
    else:
        name = f"{escape(s.name)}<br><em>{'no report yet' if state.has_results else 'not run yet'}</em>"
    try:
        h, figure = headline(s), headline_figure(s)
    except SessionError as exc:
        return f'<tr><td>{name}</td><td colspan="{len(_INDEX_COLUMNS) + 1}">problem: {escape(exc)}</td></tr>'
    cells = "".join(f"<td>{escape(_cell(h, key))}</td>" for key, _ in _INDEX_COLUMNS)
    # the figure beside the name: on a laptop's screen the numbers' columns would push it out of view
    return f"<tr><td>{name}</td><td>{_thumbnail(s, figure, state.has_report)}</td>{cells}</tr>"


def _thumbnail(s: SessionResults, figure: dict | None, has_report: bool) -> str:
    """The figure at `THUMBNAIL_PX`, a link to the session's report (to the figure itself while there
    is none), with a link to the full-size figure beneath."""
    if figure is None:
        return NOT_AVAILABLE
    full = escape(quote(f"{s.name}/{figure['file']}"))
    target = escape(quote(f"{s.name}/report.html")) if has_report else full
    image = f'<img src="{full}" alt="{escape(figure["title"])}" width="{THUMBNAIL_PX}">'
    return f'<a href="{target}">{image}</a><br><a href="{full}">full size</a>'


def _skipped_row(name: str, why: str) -> str:
    return f'<tr><td>{escape(name)}</td><td colspan="{len(_INDEX_COLUMNS) + 1}">not analysed: {escape(why)}</td></tr>'


def index_html(sessions: list[SessionResults], skipped: dict[str, str] | None = None) -> str:
    """The page linking every session's report with its headline numbers and figure; a session
    without a current report says why: the stage it failed at and its problems, or not run yet.
    ``skipped``: folders of the raw folder that are not analysed (name -> why), listed last."""
    head = "".join(f"<th>{escape(label)}</th>" for _, label in _INDEX_COLUMNS)
    rows = "".join(_index_row(s) for s in sessions)
    rows += "".join(_skipped_row(name, why) for name, why in sorted((skipped or {}).items()))
    rows = rows or f'<tr><td colspan="{len(_INDEX_COLUMNS) + 2}">{NO_SESSIONS}</td></tr>'
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>spotcal results</title>"
        f"<style>{_STYLE}</style></head><body><h1>spotcal: calibration and validation sessions</h1>"
        f"<table><tr><th>session</th><th>figure</th>{head}</tr>{rows}</table>"
        "</body></html>\n"
    )


def write_index(path, sessions: list[str], results_dir, raw_dir, skipped: dict[str, str] | None = None) -> None:
    io.write_text(path, index_html([SessionResults.of(n, results_dir, raw_dir) for n in sessions], skipped))
