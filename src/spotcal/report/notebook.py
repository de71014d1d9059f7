"""The lab report's sections (notebooks/report.py): one ``show_*`` call per section, HTML out.

A bad results file shows as its message (file and row) in the report instead of failing it.
"""

from __future__ import annotations

import base64
import functools
from pathlib import Path

import pandas as pd

from ..core.errors import SessionError
from ..export.answer import sensor_key
from .results import (
    NOT_AVAILABLE,
    STUDY_DIR,
    SessionResults,
    camera_pose_table,
    escape,
    fmt,
    frame_statuses,
    headline,
    load_manifest,
    manifests,
    read_csv,
    read_json,
    study_check_table,
    truth_accuracy,
)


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


def show_table(table: pd.DataFrame | None, what: str, max_rows: int = 60, folded: bool = False) -> None:
    """A table (text escaped), or "not available"; long tables are cut with a note, ``folded`` ones
    open on a click."""
    if table is None:
        show_missing(what)
        return
    if table.empty:
        _display_html(f"<p><strong>{escape(what)}</strong>: none.</p>")
        return
    note = f"<p><em>first {max_rows} of {len(table)} rows</em></p>" if len(table) > max_rows else ""
    body = table.head(max_rows).to_html(index=False, escape=True, float_format=lambda x: f"{x:.4g}", na_rep="")
    title = f"<strong>{escape(what)}</strong> ({len(table)} rows)"
    if folded:
        _display_html(f"<details><summary>{title}</summary>{body}{note}</details>")
    else:
        _display_html(f"<p>{title}</p>{body}{note}")


@_shows_problems
def show_figures(s: SessionResults, stage: str, what: str) -> None:
    """A stage's manifest in order, each PNG embedded in the page with its title and caption."""
    entries = dict(manifests(s.results_dir)).get(stage)
    if not entries:
        show_missing(what)
    for entry in entries or []:
        _display_html(figure_html(s.results_dir / entry["file"], entry))


def figure_html(path: Path, entry: dict) -> str:
    title, caption = escape(entry["title"]), escape(entry.get("caption", ""))
    if not path.is_file():
        return f"<h4>{title}</h4><p><em>figure {escape(entry['file'])}: {NOT_AVAILABLE}.</em></p>"
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return (
        f'<figure><h4>{title}</h4><img alt="{title}" style="max-width:100%" src="data:image/png;base64,{data}">'
        f"<figcaption>{caption}</figcaption></figure>"
    )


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


@_shows_problems
def show_headline(s: SessionResults) -> None:
    h = headline(s)
    rows = [(k, fmt(v)) for k, v in h.items() if k != "session"]
    show_table(pd.DataFrame(rows, columns=["", "value"]), f"Session {s.name}")


@_shows_problems
def show_result(s: SessionResults) -> None:
    calibration = s.calibration
    if not calibration:
        show_missing("the camera's pose (calibration sessions only)")
        return
    show_warnings(calibration.get("warnings"))
    show_table(camera_pose_table(calibration), f"{sensor_key(calibration)} per method (metres, degrees)")
    unc = calibration.get("uncertainty") or {}
    show_table(
        pd.DataFrame(
            {
                "component": ["x", "y", "z"],
                "translation_mm (1σ)": unc.get("translation_mm"),
                "rotation_deg (1σ)": unc.get("rotation_deg"),
            }
        )
        if unc
        else None,
        "Uncertainty of the recommended estimate",
    )


def show_warnings(warnings: list[str] | None) -> None:
    """calibration.json's warnings above the answer: why it may not be believed (nothing for a file without them)."""
    if warnings is None:
        return
    if not warnings:
        _display_html("<p>No warnings: the fit is consistent with the noise model and an arm's errors.</p>")
        return
    items = "".join(f"<li>{escape(w)}</li>" for w in warnings)
    _display_html(f"<div><p><strong>⚠ Do not use this answer as it is:</strong></p><ul>{items}</ul></div>")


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
    show_table(frame_statuses(s.table("frames.csv")), "Frames per status (frames.csv)")
    poses = s.table("detection_poses.csv")
    show_table(
        poses[poses["status"] != "ok"] if poses is not None and "status" in poses else None,
        "Poses given up during detection (detection_poses.csv)",
    )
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
    accuracy = read_json(s.results_dir / "accuracy.json")
    if accuracy:
        # the calibration engine only for a session with truth: keeps the kernel, like the command line, fast
        from ..calibrate.accuracy import BOUNDS, accuracy_table

        show_table(
            accuracy_table(accuracy), "The camera's pose against truth, beside the ideal estimators (accuracy.json)"
        )
        _display_html("".join(_ratio_html(accuracy, name, label) for name, label in BOUNDS.items()))
    show_table(truth_accuracy(s, with_pose=not accuracy), "Accuracy against the simulator's truth")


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
