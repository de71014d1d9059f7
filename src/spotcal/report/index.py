"""results/index.html, a dashboard: every session's status on the first screen, then a table per
kind and target (the columns that apply to it) with each session's answer, held-out error, poses and
figure, linking its report; a session without a current report says why (the stage it failed at
and its problems, or not run yet)."""

from __future__ import annotations

from dataclasses import dataclass
from urllib.parse import quote

from ..core import io
from ..core.errors import SessionError
from ..problems import Problem, read_problems
from .answerbox import answer, significant
from .results import NOT_AVAILABLE, SessionResults, escape, headline, manifest_paths, manifests

THUMBNAIL_PX = 220
NO_SESSIONS = (
    "No session yet: put each in a folder of its own under the raw folder (data/raw/, docs/session-format.md) "
    "and run <code>make report</code> again, or run <code>make demo</code> for the thesis's experiments "
    "on the digital twin."
)
# The reports' look (nbconvert's JupyterLab page and the report's own `notebook.STYLE`): its fonts,
# its tables, the answer box's green and the warnings' orange; nothing fetched. Fits 1280 px: the
# table takes the window's width and its text wraps.
_STYLE = f"""
body {{ font-family: system-ui, -apple-system, 'Segoe UI', helvetica, arial, sans-serif; font-size: 14px;
  color: rgba(0, 0, 0, 0.87); margin: 12px 16px; line-height: 1.35; }}
h1 {{ font-size: 1.5em; margin: 0.2em 0 0.3em; }}
h2 {{ font-size: 1.15em; margin: 0.9em 0 0.3em; }}
a {{ color: #0d47a1; }}
table {{ border-collapse: collapse; width: 100%; table-layout: auto; font-size: 13px; }}
th {{ text-align: left; font-weight: 600; border-bottom: 1px solid #616161; padding: 4px 6px; vertical-align: bottom; }}
td {{ padding: 5px 6px; vertical-align: top; border-bottom: 1px solid #e0e0e0; overflow-wrap: anywhere; }}
tbody tr:nth-child(odd) {{ background: #f5f5f5; }}
td.num {{ white-space: nowrap; font-variant-numeric: tabular-nums; }}
img {{ width: {THUMBNAIL_PX}px; display: block; }}
.status {{ display: inline-block; padding: 1px 8px; border-radius: 10px; font-weight: 600; color: #fff; }}
.status.ok {{ background: #2e7d32; }}
.status.warned {{ background: #e65100; }}
.status.failed {{ background: #b71c1c; }}
.status.pending {{ background: #757575; }}
.strip {{ display: flex; flex-wrap: wrap; gap: 4px 10px; margin: 0.2em 0 0.6em; }}
.strip a {{ text-decoration: none; color: inherit; white-space: nowrap; }}
.small {{ font-size: 0.92em; color: #424242; }}
ul.why {{ margin: 0.3em 0 0; padding-left: 1.2em; }}
.legend {{ font-size: 0.92em; color: #424242; margin: 0 0 0.4em; }}
"""
STATUS_LABELS = {"ok": "ok", "warned": "warned", "failed": "failed", "pending": "not run"}


# The figures that show a session's answer, best first: a calibration's rig (calibrate.figures.add_rig,
# with a thumbnail of its own), its held-out validation, a static session's dot search (Table 2).
ANSWER_FIGURES = ("plots/rig.png", "plots/validation_per_pose.png", "plots/table2_dot_search.png")
ADVICE = {"plan"}  # the planner's next poses: advice for the next session, not this one's result


def _span(text: str, cls: str = "small") -> str:
    return f'<span class="{cls}">{text}</span>'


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
    """A session failed at the first stage in problems.csv that has not written its manifest, by a row
    that is no warning: a stage that stops on bad input writes none and records why, one that only
    warned writes its manifest, unless a later stage of its job stopped (the calibration job's thesis
    analysis or planning: Snakemake then removes every output of the job). A report.html left from
    an earlier run does not hide a failure of this one."""
    problems = read_problems(s.results_dir / "problems.csv")
    finished = manifest_paths(s.results_dir)
    stopped = (p for p in problems if p.stage not in finished and not p.message.startswith("warning:"))
    failed = next((p.stage for p in stopped), None)
    return SessionState(failed, problems, (s.results_dir / "report.html").is_file(), bool(problems or finished))


def problems_html(problems: list[Problem]) -> str:
    """The problems as a list: stage, file, row and message, all escaped."""
    items = "".join(
        f"<li>[{escape(p.stage)}] <code>{escape(p.file)}</code>"
        f"{'' if p.row is None else f', row {p.row}'}: {escape(p.message)}</li>"
        for p in problems
    )
    return f"<ul>{items}</ul>"


@dataclass
class Group:
    """Sessions of one kind and target, in a table of the columns that apply to them."""

    id: str
    title: str
    columns: list[tuple[str, str]]  # (key, heading) after the figure, the session and its status


CALIBRATION_COLUMNS = [
    ("answer", "the answer: mm and degrees ± 1σ"),
    ("loo", "held-out poses: median / p95"),
    ("poses", "poses"),
]
GROUPS = {
    "four_dots": Group(
        "four-dot",
        "Calibrations with the four-dot plate",
        [*CALIBRATION_COLUMNS, ("err_tot", "thesis: err_tot after the last step")],
    ),
    "points": Group("targets", "Calibrations with other targets", CALIBRATION_COLUMNS),
    "static": Group("static", "Static sessions (no camera pose)", [("frames", "frames"), ("dot_search", "dot search")]),
}


def _group(s: SessionResults) -> str:
    found = s.outline
    return "static" if found.kind == "static" else ("points" if found.points else "four_dots")


def _status(s: SessionResults, state: SessionState) -> tuple[str, str]:
    """(status, its details as HTML): failed (the stage and its problems), warned (the calibration's
    warnings, each spelled out), ok, or pending (not run, or no report yet)."""
    if state.failed:
        return "failed", f"at {escape(state.failed)}{problems_html(state.problems)}"
    warnings = (s.calibration or {}).get("warnings") or []
    if warnings:
        return "warned", '<ul class="why">' + "".join(f"<li>{escape(w)}</li>" for w in warnings) + "</ul>"
    if not state.has_report:
        why = s.outline.settings_problem  # session.yaml that cannot be used: its detect job records why
        said = "no report yet" if state.has_results else "not run yet"
        return "pending", _span(f"{said}: {escape(why)}" if why else said)
    return "ok", ""


def _answer_cell(calibration: dict | None) -> str:
    """The recommended pose in mm and degrees, each number at the precision its 1σ supports."""
    if not calibration:
        return NOT_AVAILABLE
    shown = answer(calibration)
    position = ", ".join(f"{axis} {value}" for axis, value in zip("xyz", shown["position_mm"]))
    angles = ", ".join(f"{name} {value}" for name, value in zip(("roll", "pitch", "yaw"), shown["rpy_deg"]))
    sigma = [v for v in shown["rotation_sigma_deg"] if v is not None]
    low, high = (min(sigma, key=float), max(sigma, key=float)) if sigma else (None, None)
    about = "" if not sigma else f" (1σ {low}° about x, y, z)" if low == high else f" (1σ {low}–{high}° about x, y, z)"
    return f"{_span(escape(shown['key']))}<br>{escape(position)} mm<br>{escape(angles)}°{_span(escape(about))}"


def _loo_cell(calibration: dict | None) -> str:
    validation = (calibration or {}).get("validation") or {}
    if validation.get("loo_px_median") is None:
        return NOT_AVAILABLE
    lines = [
        f"{significant(validation[f'loo_{unit}_median'])} / {significant(validation.get(f'loo_{unit}_p95'))} {unit}"
        for unit in ("mm", "px")
        if validation.get(f"loo_{unit}_median") is not None
    ]
    return "<br>".join(escape(line) for line in lines)


def _poses_cell(calibration: dict | None) -> str:
    if not calibration:
        return NOT_AVAILABLE
    method = (calibration.get("methods") or {}).get(calibration.get("method"), calibration)
    used = method.get("poses_used")
    rejected = len(calibration.get("poses_rejected") or [])
    return f"{len(used) if isinstance(used, list) else '?'} used<br>{rejected} rejected"


def _cells(s: SessionResults, h: dict) -> dict[str, str]:
    """Every column's cell of a session as HTML (text escaped)."""
    calibration = s.calibration
    frames = (
        NOT_AVAILABLE
        if h["frames_ok"] is None
        else f"{h['frames_ok']} of {h['frames_ok'] + h['frames_rejected']} accepted"
    )
    dot_search = h["dot_search_mm"]
    return {
        "answer": _answer_cell(calibration),
        "loo": _loo_cell(calibration),
        "poses": _poses_cell(calibration),
        "err_tot": NOT_AVAILABLE if h["err_tot_mm"] is None else f"{significant(h['err_tot_mm'])} mm",
        "frames": frames,
        "dot_search": "—"
        if dot_search is None
        else f"Δp median {significant(dot_search[0])} mm, largest {significant(dot_search[1])} mm",
    }


def _anchor(name: str) -> str:
    return "session-" + escape(quote(name, safe=""))


def _index_row(s: SessionResults, group: Group, state: SessionState, status: tuple[str, str]) -> str:
    link = f'<a href="{escape(quote(f"{s.name}/report.html"))}">'
    name = f"{link}{escape(s.name)}</a>" if state.has_report and not state.failed else escape(s.name)
    if state.failed and state.has_report:
        name += f"<br>{_span(f'({link}previous report</a>)')}"
    kind, details = status
    chip = f'<span class="status {kind}" data-status="{kind}">{STATUS_LABELS[kind]}</span>'
    head = f'<tr id="{_anchor(s.name)}">'
    width = len(group.columns)
    lead = f'{head}<td>{NOT_AVAILABLE}</td><td>{name}</td><td colspan="{width + 1}">'
    if state.failed:
        return f"{lead}{chip} {details}</td></tr>"
    try:
        h, figure = headline(s), headline_figure(s)
        cells = _cells(s, h)
    except SessionError as exc:
        return f"{lead}problem: {escape(exc)}</td></tr>"
    shows_frames = h["frames_ok"] is not None and "frames" not in dict(group.columns)
    frames = f"<br>{_span(cells['frames'])}" if shows_frames else ""
    body = "".join(f'<td class="num">{cells[key]}</td>' for key, _ in group.columns)
    # the figure first: beside the name, where the numbers' columns cannot push it out of view
    return (
        f"{head}<td>{_thumbnail(s, figure, state.has_report)}</td><td>{name}{frames}</td>"
        f"<td>{chip}{details}</td>{body}</tr>"
    )


def _thumbnail(s: SessionResults, figure: dict | None, has_report: bool) -> str:
    """The figure's thumbnail (its manifest entry's own, drawn for this size, where it has one) at
    `THUMBNAIL_PX`, a link to the session's report (to the figure itself while there is none), with
    a link to the full-size figure beneath."""
    if figure is None:
        return NOT_AVAILABLE
    full = escape(quote(f"{s.name}/{figure['file']}"))
    small = figure.get("thumbnail")
    shown = escape(quote(f"{s.name}/{small}")) if small and (s.results_dir / small).is_file() else full
    target = escape(quote(f"{s.name}/report.html")) if has_report else full
    image = f'<img src="{shown}" alt="{escape(figure["title"])}" width="{THUMBNAIL_PX}">'
    return f'<a href="{target}">{image}</a><a class="small" href="{full}">full size</a>'


def _table(group: Group, rows: list[str]) -> str:
    head = "".join(f"<th>{escape(label)}</th>" for _, label in group.columns)
    return (
        f'<h2 id="{group.id}">{escape(group.title)}</h2>'
        f"<table><thead><tr><th>figure</th><th>session</th><th>status</th>{head}</tr></thead>"
        f"<tbody>{''.join(rows)}</tbody></table>"
    )


def _strip(found: list[tuple[SessionResults, str]]) -> str:
    """Every session's status on one line or two at the top: all of them on the first screen."""
    chips = "".join(
        f'<a href="#{_anchor(s.name)}" data-session="{escape(s.name)}">'
        f'<span class="status {kind}" data-status="{kind}">{STATUS_LABELS[kind]}</span> {escape(s.name)}</a>'
        for s, kind in found
    )
    counts = {kind: sum(k == kind for _, k in found) for kind in STATUS_LABELS}
    said = ", ".join(f"{n} {STATUS_LABELS[kind]}" for kind, n in counts.items() if n)
    sessions = f"{len(found)} session{'s' * (len(found) != 1)}"
    return f'<p class="legend">{sessions}: {said}.</p><nav class="strip">{chips}</nav>'


def index_html(sessions: list[SessionResults], skipped: dict[str, str] | None = None) -> str:
    """The dashboard linking every session's report: its status (ok, warned, failed; the warnings
    and problems spelled out), its answer, held-out error and poses, the columns of its target's
    table, and its figure; a session without a current report says why. ``skipped``: folders of the
    raw folder that are not analysed (name -> why), listed last."""
    rows: dict[str, list[str]] = {key: [] for key in GROUPS}
    found = []
    for s in sessions:
        state = session_state(s)
        status = _status(s, state)
        found.append((s, status[0]))
        key = _group(s)
        rows[key].append(_index_row(s, GROUPS[key], state, status))
    tables = "".join(_table(GROUPS[key], rows[key]) for key in GROUPS if rows[key])
    if skipped:
        items = "".join(
            f"<li>{escape(name)}: not analysed: {escape(why)}</li>" for name, why in sorted(skipped.items())
        )
        tables += f'<h2 id="skipped">Folders not analysed</h2><ul>{items}</ul>'
    body = (_strip(found) + tables) if (found or skipped) else f"<p>{NO_SESSIONS}</p>"
    return (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        "<meta name='viewport' content='width=device-width, initial-scale=1'><title>spotcal results</title>"
        f"<style>{_STYLE}</style></head><body><h1>spotcal: calibration and validation sessions</h1>"
        f"{body}</body></html>\n"
    )


def write_index(path, sessions: list[str], results_dir, raw_dir, skipped: dict[str, str] | None = None) -> None:
    io.write_text(path, index_html([SessionResults.of(n, results_dir, raw_dir) for n in sessions], skipped))
