"""The lab report's sections (notebooks/report.py): `show_top` (the link back to the index, the
contents, the answer box), then `show_section` for each section the session's kind has
(`spotcal.report.sections`), HTML out.

A bad results file shows as its message (file and row) in the report instead of failing it.
"""

from __future__ import annotations

import base64
import functools
from pathlib import Path

import pandas as pd

from ..core.errors import SessionError
from ..core.labels import label
from ..export.answer import CONVENTION_TEXT, SENSOR_KEYS, sensor_key
from ..export.stage import EXPORTS
from .answerbox import RIG_FIGURE, answer_html, rounded, row_places
from .results import (
    NOT_AVAILABLE,
    STUDY_DIR,
    SessionResults,
    camera_pose_table,
    escape,
    fmt,
    frame_statuses,
    load_manifest,
    manifests,
    read_csv,
    read_json,
    study_check_table,
    truth_accuracy,
)
from .sections import Section, sections


def _shows_problems(show):
    """A bad results file shows as its message (file and row) in the report, not a failed report."""

    @functools.wraps(show)
    def guarded(*args, **kwargs):
        try:
            show(*args, **kwargs)
        except SessionError as exc:
            _display_html(f"<p><strong>problem:</strong> {escape(exc)}</p>")

    return guarded


def _display_html(text: str) -> None:
    from IPython.display import HTML, display

    display(HTML(text))


def show_missing(what: str) -> None:
    _display_html(f"<p><em>{escape(what)}: {NOT_AVAILABLE}.</em></p>")


def show_table(
    table: pd.DataFrame | None,
    what: str,
    max_rows: int = 60,
    folded: bool = False,
    decimals: dict | None = None,
    css_class: str = "",
) -> None:
    """A table (text escaped), or "not available"; long tables are cut with a note, ``folded`` ones
    open on a click. Numbers show 4 significant digits, those of the ``decimals`` columns that many
    places; ``css_class`` names the table's own look (`STYLE`)."""
    if table is None:
        show_missing(what)
        return
    if table.empty:
        _display_html(f"<p><strong>{escape(what)}</strong>: none.</p>")
        return
    note = f"<p><em>first {max_rows} of {len(table)} rows</em></p>" if len(table) > max_rows else ""
    formatters = {column: functools.partial(_fixed, places=places) for column, places in (decimals or {}).items()}
    body = table.head(max_rows).to_html(
        index=False, escape=True, float_format=lambda x: f"{x:.4g}", na_rep="", formatters=formatters
    )
    body = f'<div class="{escape(css_class)}">{body}</div>' if css_class else body
    title = f"<strong>{escape(what)}</strong> ({len(table)} row{'s' * (len(table) != 1)})"
    if folded:
        _display_html(f"<details><summary>{title}</summary>{body}{note}</details>")
    else:
        _display_html(f"<p>{title}</p>{body}{note}")


def _fixed(value, places: int) -> str:
    return "" if pd.isna(value) else f"{value:.{places}f}"


@_shows_problems
def show_figures(s: SessionResults, stage: str, what: str, files=None, leave_out=()) -> None:
    """A stage's manifest in order (only the ``files`` where given, none of ``leave_out``), each PNG
    embedded in the page with its title and caption."""
    entries = [
        e
        for e in dict(manifests(s.results_dir)).get(stage) or []
        if (files is None or e["file"] in files) and e["file"] not in leave_out
    ]
    if not entries:
        show_missing(what)
    for entry in entries:
        _display_html(figure_html(s.results_dir / entry["file"], entry))


def _png_src(path: Path) -> str:
    """A PNG file as an <img> src: the page carries its figures (no file beside it needed)."""
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def figure_html(path: Path, entry: dict) -> str:
    title, caption = escape(entry["title"]), escape(entry.get("caption", ""))
    if not path.is_file():
        return f"<h4>{title}</h4><p><em>figure {escape(entry['file'])}: {NOT_AVAILABLE}.</em></p>"
    return (
        f'<figure id="{figure_id(entry["file"])}"><h4>{title}</h4>'
        f'<img alt="{title}" style="max-width:100%" src="{_png_src(path)}">'
        f"<figcaption>{caption}</figcaption></figure>"
    )


def figure_id(file: str) -> str:
    """A figure's anchor on the page, from its file (unique within a session's results)."""
    return "fig-" + escape(Path(file).stem)


@_shows_problems
def show_study(s: SessionResults) -> None:
    """The simulated planning study beside the session's own plan: figure, check and table."""
    folder = s.results_dir.parent / STUDY_DIR
    manifest = folder / "plan_study_figures.json"
    if not manifest.is_file():
        show_missing(f"the simulated planning study ({STUDY_DIR}/, rule plan_study)")
        return
    for entry in load_manifest(manifest):
        _display_html(figure_html(folder / entry["file"], entry))
    headline = read_json(folder / "headline.json")
    show_table(
        None if headline is None else study_check_table(headline),
        f"Planner after 8 poses against random after 17, median over {headline['seeds'] if headline else '?'} seeds",
    )
    show_table(
        read_csv(folder / "tables" / "plan_study.csv"),
        "True error of camera_in_base by strategy and number of poses (tables/plan_study.csv)",
        folded=True,
    )


# The page's own look: nbconvert's lab template styles the rest, and nothing is fetched.
STYLE = """<style>
.spotcal-nav { font-size: 0.95em; line-height: 1.5; }
h1.spotcal-title { font-size: 1.6em; margin: 0.3em 0 0.2em; }
.spotcal-answer { border: 2px solid #2e7d32; border-radius: 6px; padding: 0.4em 1em 0.6em; margin: 0.6em 0; }
.spotcal-answer h2 { margin-top: 0.3em; font-size: 1.4em; }
.spotcal-answer-body > div { flex: 0 0 auto; max-width: 700px; }
.spotcal-small { font-size: 0.9em; line-height: 1.4; }
.spotcal-answer-body { display: flex; flex-wrap: wrap; gap: 1em; align-items: flex-start; }
.spotcal-answer-body table { font-size: 1em; }
.spotcal-answer-body td, .spotcal-answer-body th { text-align: left; padding: 0.25em 0.45em; white-space: nowrap; }
.spotcal-answer-body figure { margin: 0; flex: 1 1 420px; min-width: 400px; max-width: 640px; }
.spotcal-answer-body figure img { max-width: 100%; }
.spotcal-expect { font-size: 1.1em; margin: 0.3em 0 0.5em; }
.spotcal-answer-body figcaption { font-size: 0.9em; }
.spotcal-methods table { font-size: 0.9em; }
.spotcal-methods th { white-space: normal; max-width: 7em; vertical-align: bottom; }
.spotcal-methods td:first-child { white-space: normal; min-width: 12em; text-align: left; }
.spotcal-warnings { background: #fff3e0; border-left: 4px solid #e65100; padding: 0.4em 0.4em 0.4em 1.6em; }
</style>"""


def sections_of(s: SessionResults, study: bool = False) -> list[Section]:
    """The sections of ``s``'s report (`spotcal.report.sections`) from its raw folder's outline."""
    return sections(s.outline, study)


def contents_html(chosen: list[Section]) -> str:
    """The link back to the index and the table of contents, one line each."""
    links = " · ".join(f'<a href="#{escape(x.id)}" title="{escape(x.title)}">{escape(x.short)}</a>' for x in chosen)
    return (
        '<nav class="spotcal-nav"><a href="../index.html">← all sessions (index)</a><br>'
        f"<strong>Contents:</strong> {links}</nav>"
    )


@_shows_problems
def show_top(s: SessionResults, chosen: list[Section]) -> None:
    """The top of the page: link back, contents, what the session is and, for a calibration, the answer."""
    _display_html(
        STYLE
        + contents_html(chosen)
        + f'<h1 class="spotcal-title">Session {escape(s.name)}</h1><p>{escape(summary(s))}</p>'
    )
    if any(x.id == "answer" for x in chosen):
        show_answer(s)


SETUPS = {"eye_to_hand": ", the camera fixed (eye-to-hand)", "eye_in_hand": ", the camera on the arm (eye-in-hand)"}


def summary(s: SessionResults) -> str:
    """One sentence: the session's kind, target and setup, and its frames."""
    found = s.outline
    target = "the four-dot plate" if not found.points else f"a {found.target} target"
    what = (
        "the camera's pose from the robot's poses"
        if found.kind == "calibration"
        else "where the target is in the camera frame (no camera pose is estimated)"
    )
    statuses = frame_statuses(s.table("frames.csv"))
    frames = ""
    if statuses is not None:
        ok = int(statuses.loc[statuses["status"] == "ok", "frames"].sum())
        frames = f"; {ok} of {int(statuses['frames'].sum())} frames accepted"
    named = f", searching with calibration session {found.calibration}" if found.calibration else ""
    setup = SETUPS.get((s.calibration or {}).get("setup"), "") if found.kind == "calibration" else ""
    return f"A {found.kind} session with {target}{setup}{named}: {what}{frames}."


def show_answer(s: SessionResults) -> None:
    """The answer box (`spotcal.report.answerbox`) with the rig's picture beside it."""
    calibration = s.calibration
    if not calibration:
        show_missing("the answer (calibration.json; see the problems under Frames)")
        return
    entry = next((e for _, es in manifests(s.results_dir) for e in es if e["file"] == RIG_FIGURE), None)
    path = s.results_dir / RIG_FIGURE
    figure = ""
    if entry and path.is_file():
        figure = (
            f'<figure class="spotcal-rig"><a href="#{figure_id(RIG_FIGURE)}"><img alt="{escape(entry["title"])}" '
            f'src="{_png_src(path)}"></a><figcaption>{escape(RIG_CAPTION)}</figcaption></figure>'
        )
    exports = (
        "<p><strong>For robot software:</strong> the files in "
        f'<a href="export/README.txt"><code>results/{escape(s.name)}/export/</code></a>, '
        "the ROS 2 launch file or command, a YAML with the 1σ, mm with each controller's rotation convention "
        '(<a href="#exports">which file where</a>).</p>'
    )
    _display_html(answer_html(calibration, figure, exports))


# The rig's picture in the answer box: what it shows in a line (the figure's own caption, in the
# calibration section, says it in full).
RIG_CAPTION = (
    "The rig to scale: the base frame, the effector at each pose (blue used, red rejected), the target "
    "and the camera's field of view; right, the target as the camera sees it at each pose."
)


@_shows_problems
def show_section(s: SessionResults, section: Section) -> None:
    """A section's heading and content (the answer is in `show_top`'s box)."""
    if section.id == "answer":
        return
    intro = f"<p>{escape(section.intro)}</p>" if section.intro else ""
    _display_html(f'<h2 id="{escape(section.id)}">{escape(section.title)}</h2>{intro}')
    SHOWS[section.id](s)


# The arm's figure (calibrate_figures.json) has a section of its own.
ARM_FIGURE = "plots/arm_correction.png"
ONE_POINT_ARM = (
    "No model of the arm's error is fitted for a one-point target: its readings are used as the arm reports "
    'them (docs/calibration.md, "One-point targets").'
)


@_shows_problems
def show_arm(s: SessionResults) -> None:
    """What the arm's error model means, every model tried with its held-out errors, and its figure."""
    calibration = s.calibration or {}
    arm = calibration.get("arm_model")
    if not arm and "target_mount_orientation_estimated" in calibration:
        _display_html(f"<p>{escape(ONE_POINT_ARM)}</p>")
        return
    if not arm:
        show_missing("the arm's error model (calibration.json arm_model)")
        return
    if arm.get("meaning"):
        _display_html(f"<p><strong>{escape(arm['meaning'])}</strong></p>")
    show_table(arm_models_table(arm), "Every arm model tried, judged by the poses it did not see (calibration.json)")
    if arm["name"] != "plain":  # the readings as reported: no correction to draw (calibrate.figures)
        show_figures(s, "calibrate", "the arm's error figure", files=(ARM_FIGURE,))


def arm_models_table(arm: dict) -> pd.DataFrame:
    """One row per arm model tried: its held-out errors and the paired test that kept or refused it."""
    rows = [
        {
            "model": label(name) + (" ✓" if name == arm["name"] else ""),
            "what": m.get("what", ""),
            "held-out median (px)": m.get("loo_px_median"),
            "held-out p95 (px)": m.get("loo_px_p95"),
            "against": label(m["against"]) if "against" in m else "",
            "paired t": m.get("paired_t"),
        }
        for name, m in (arm.get("models") or {}).items()
    ]
    return pd.DataFrame(rows)


def show_methods(s: SessionResults) -> None:
    """Every method's pose beside the recommended one, and the 1σ two ways."""
    calibration = s.calibration
    if not calibration:
        show_missing("calibration.json")
        return
    key = sensor_key(calibration)
    show_table(
        camera_pose_table(calibration),
        f"The {key} of every method, in mm and degrees; ✓ marks the recommended one, and the two "
        "columns after the angles say how far each method's answer is from it. An angle near ±180° "
        "may show either sign.",
        css_class="spotcal-methods",
    )
    unc = calibration.get("uncertainty") or {}
    show_table(sigma_table(unc) if unc else None, sigma_caption(unc, SENSOR_KEYS[key]))


def sigma_table(uncertainty: dict) -> pd.DataFrame:
    """The recommended estimate's 1σ per axis as text, each column at the precision of its smallest
    1σ, the bootstrap's beside the model's where there is one."""
    columns = {
        "translation 1σ (mm)": uncertainty.get("translation_mm"),
        "rotation 1σ (°)": uncertainty.get("rotation_deg"),
    }
    boot = uncertainty.get("bootstrap") or {}
    if boot:
        columns["bootstrap translation 1σ (mm)"] = boot.get("translation_mm")
        columns["bootstrap rotation 1σ (°)"] = boot.get("rotation_deg")
    table = {"axis": ["x", "y", "z"]}
    for name, values in columns.items():
        values = list(values or [None] * 3)
        places = row_places(values)
        table[name] = ["—" if v is None else rounded(v, places) for v in values]
    return pd.DataFrame(table)


def sigma_caption(uncertainty: dict, parent: str) -> str:
    """The 1σ table's caption as a sentence: what the numbers are and how they were found."""
    model = uncertainty.get("model") or ""
    if model.startswith("cluster-robust Jacobian sandwich"):
        weighted = "weighted by the noise model" in model
        how = "from the fit's Jacobian and its residuals grouped by pose (a cluster-robust sandwich, CR3), " + (
            "the fit weighted by the noise model" if weighted else "the fit unweighted"
        )
    else:
        how = f"by the model “{model}”" if model else "by a model the file does not name"
    boot = uncertainty.get("bootstrap") or {}
    check = f"; beside it, the spread over {boot.get('samples')} resamplings of the poses (bootstrap)" if boot else ""
    return (
        f"The recommended estimate's 1σ: shifts along, and small rotations about, the {parent} frame's "
        f"x, y, z axes, {how}{check}."
    )


def show_exports(s: SessionResults) -> None:
    """The export files, each with where it goes, linked."""
    folder = s.results_dir / "export"
    rows = "".join(
        f'<tr><td><a href="export/{escape(name)}"><code>{escape(name)}</code></a>'
        f"{'' if (folder / name).is_file() else ' (' + NOT_AVAILABLE + ')'}</td><td>{escape(' '.join(lines))}</td></tr>"
        for name, lines in {**EXPORTS, "README.txt": ["this list and the frames, beside the files"]}.items()
    )
    _display_html(
        f"<p>In <code>results/{escape(s.name)}/export/</code> (its README.txt says the same): the "
        f"{escape(CONVENTION_TEXT)}.</p>"
        f"<table><tr><th>file</th><th>use it for</th></tr>{rows}</table>"
    )


@_shows_problems
def show_camera(s: SessionResults) -> None:
    """camera.json: each intrinsic, its 1σ where estimated, where it came from and the fit's RMS."""
    camera = read_json(s.results_dir / "camera.json")
    if not camera:
        show_missing("camera.json (sessions of any target but the four-dot plate)")
        return
    names = ["fx", "fy", "cx", "cy", *(f"dist[{k}]" for k in range(len(camera["dist"])))]
    values = [camera[k] for k in ("fx", "fy", "cx", "cy")] + list(camera["dist"])
    sigma = camera.get("sigma") or {}
    sigmas = [sigma.get(k) for k in ("fx", "fy", "cx", "cy")] + list(sigma.get("dist") or [None] * len(camera["dist"]))
    show_table(
        pd.DataFrame({"intrinsic": names, "value": values, "1σ": sigmas}),
        f"Camera {camera['width']}x{camera['height']} px from {camera['source']}: "
        f"RMS {fmt(camera.get('rms_px'))} px over {camera.get('views')} views",
    )


@_shows_problems
def show_rejections(s: SessionResults) -> None:
    """Frames per status, the poses given up (four-dot plate) or rejected (calibration), and problems.csv."""
    found = s.outline
    show_table(frame_statuses(s.table("frames.csv")), "Frames per status (frames.csv)")
    if not found.points:
        poses = s.table("detection_poses.csv")
        show_table(
            poses[poses["status"] != "ok"] if poses is not None and "status" in poses else None,
            "Poses given up during detection (detection_poses.csv)",
        )
    if found.kind == "calibration":
        calibration = s.calibration
        show_table(
            pd.DataFrame(calibration.get("poses_rejected") or [], columns=["pose", "reason"]) if calibration else None,
            "Poses rejected by the calibration (calibration.json)",
        )
    show_table(s.table("problems.csv"), "Problems with the input (problems.csv)")


@_shows_problems
def show_tables(s: SessionResults) -> None:
    paths = sorted((s.results_dir / "tables").glob("*.csv"))
    if not paths:
        show_missing("tables/")
    for path in paths:
        show_table(read_csv(path), f"tables/{path.name}", folded=True)


@_shows_problems
def show_truth(s: SessionResults) -> None:
    accuracy = s.accuracy
    if accuracy:
        # the calibration engine only for a session with truth: keeps the kernel, like the command line, fast
        from ..calibrate.accuracy import BOUNDS, accuracy_table

        show_table(
            accuracy_table(accuracy),
            "The camera's pose against truth, beside the ideal estimators (calibration.json, accuracy)",
        )
        _display_html("".join(_ratio_html(accuracy, name, label) for name, label in BOUNDS.items()))
    rest = truth_accuracy(s, with_pose=not accuracy)  # dots and plate positions: the four-dot plate's only
    if rest is not None or not accuracy:
        show_table(rest, "Accuracy against the simulator's truth")


def _ratio_html(accuracy: dict, name: str, label: str) -> str:
    """The recommended estimate's true error over one ideal bound's RMS; nothing for a bound the
    document lacks (accuracy.json written before the bound existed)."""
    ratio = accuracy.get(f"recommended_over_{name}")
    if ratio is None:
        return ""
    floor = accuracy.get(name, {}).get("noise", {}).get("floor_px")
    return (
        f"<p>Recommended estimate over the {escape(label)} bound (per-pose floor {escape(fmt(floor))} px): "
        f"translation {escape(fmt(ratio.get('translation')))}, rotation {escape(fmt(ratio.get('rotation')))}.</p>"
    )


def show_thesis(s: SessionResults) -> None:
    show_figures(s, "thesis", "the thesis's figures")
    if s.outline.kind == "calibration":
        show_table(s.table("incremental.csv"), "Table 1: incremental calibration (incremental.csv)")


def show_plan(s: SessionResults) -> None:
    show_figures(s, "plan", "pose planning")
    show_table(s.table("plan.csv"), "Proposed next poses and predicted 1σ (plan.csv)")


def show_intrinsics(s: SessionResults) -> None:
    show_camera(s)
    show_figures(s, "intrinsics", "intrinsics figures")


# What each section shows (`spotcal.report.sections` decides which a session has).
SHOWS = {
    "frames": show_rejections,
    "detect": lambda s: show_figures(s, "detect", "detection figures"),
    "camera": show_intrinsics,
    "calibrate": lambda s: show_figures(s, "calibrate", "calibration figures", leave_out=(ARM_FIGURE,)),
    "arm": show_arm,
    "methods": show_methods,
    "thesis": show_thesis,
    "plan": show_plan,
    "study": show_study,
    "exports": show_exports,
    "tables": show_tables,
    "truth": show_truth,
}
