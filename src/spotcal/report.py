"""Reading a session's results for the lab report and the index page (docs/outputs.md).

Everything here tolerates missing inputs: a stage that has not run (or does not apply to the
session's kind) shows as "not available" instead of failing the report. Every piece of text that
comes from an input file is HTML-escaped before it reaches a page.
"""

from __future__ import annotations

import base64
import functools
import html
import json
import os
import sys
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from . import io
from .problems import Problem, read_problems
from .session import SessionError, read_yaml
from .transforms import Transform

# The order in which stage manifests appear in the report (thesis order); others follow by name.
STAGE_ORDER = ("detect", "localise", "calibrate", "dot_search", "plan")
NOT_AVAILABLE = "not available"


def load_manifest(path) -> list[dict]:
    """A ``<stage>_figures.json``: a list of ``{file, title, caption}``, files inside the session folder."""
    path = Path(path)
    try:
        entries = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise SessionError(path, f"cannot read ({exc})") from None
    except json.JSONDecodeError as exc:
        raise SessionError(path, f"not valid JSON ({exc.msg})", exc.lineno) from None
    if not isinstance(entries, list):
        raise SessionError(path, "expected a list of {file, title, caption}")
    root = path.parent.resolve()
    for row, entry in enumerate(entries, start=1):
        if not isinstance(entry, dict) or not all(isinstance(entry.get(k), str) for k in ("file", "title")):
            raise SessionError(path, "each entry needs the strings 'file' and 'title'", row)
        if root not in (root / entry["file"]).resolve().parents:
            raise SessionError(path, f"file '{entry['file']}' lies outside the session's results folder", row)
    return entries


def manifest_paths(session_dir) -> dict[str, Path]:
    """stage -> its ``<stage>_figures.json``, for the stages that have written one (i.e. finished)."""
    return {p.name[: -len("_figures.json")]: p for p in Path(session_dir).glob("*_figures.json")}


def manifests(session_dir) -> list[tuple[str, list[dict]]]:
    """Every ``*_figures.json`` of a session as (stage, entries), stages in thesis order."""
    found = manifest_paths(session_dir)
    order = sorted(found, key=lambda s: (STAGE_ORDER.index(s) if s in STAGE_ORDER else len(STAGE_ORDER), s))
    return [(stage, load_manifest(found[stage])) for stage in order]


def read_csv(path) -> pd.DataFrame | None:
    """A results table, or None where the stage has not written it."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        return pd.read_csv(path)
    except pd.errors.EmptyDataError:
        return pd.DataFrame()
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise SessionError(path, f"malformed CSV ({str(exc).strip()})") from None


def read_json(path) -> dict | None:
    """A results document, or None where the stage has not written it."""
    path = Path(path)
    return io.read_json(path) if path.is_file() else None


@dataclass
class SessionResults:
    """Paths of one session: its results folder and its raw folder (for truth only)."""

    name: str
    results_dir: Path
    raw_dir: Path

    @classmethod
    def of(cls, name: str, results_dir, raw_dir) -> "SessionResults":
        return cls(name, Path(results_dir) / name, Path(raw_dir) / name)

    def table(self, name: str) -> pd.DataFrame | None:
        return read_csv(self.results_dir / name)

    @property
    def calibration(self) -> dict | None:
        return read_json(self.results_dir / "calibration.json")

    @property
    def truth(self) -> dict | None:
        path = self.raw_dir / "truth.yaml"
        return read_yaml(path) if path.is_file() else None

    @property
    def kind(self) -> str:
        path = self.raw_dir / "session.yaml"
        try:
            doc = read_yaml(path) if path.is_file() else {}
        except SessionError:
            return "unknown (session.yaml unreadable)"
        return doc.get("kind", "calibration") if isinstance(doc, dict) else "calibration"


def frame_statuses(frames: pd.DataFrame | None) -> pd.DataFrame | None:
    """Frames per status (``ok`` first, then reasons by count), from frames.csv."""
    if frames is None or "status" not in frames:
        return None
    counts = frames["status"].fillna("unknown").value_counts()
    order = sorted(counts.index, key=lambda s: (s != "ok", -counts[s], s))
    return pd.DataFrame({"status": order, "frames": [int(counts[s]) for s in order]})


def camera_pose_table(calibration: dict) -> pd.DataFrame:
    """camera_in_base of every method: translation (m), roll-pitch-yaw and ZYZ Euler angles (deg)."""
    rows = []
    methods = calibration.get("methods") or {calibration.get("method", "result"): calibration}
    for name, result in methods.items():
        pose = Transform.from_matrix(result["camera_in_base"], "camera", "base")
        tx, ty, tz = pose.translation_m
        roll, pitch, yaw = pose.euler_deg("xyz")
        with warnings.catch_warnings():  # a camera looking straight down is ZYZ's singular θ = 180°
            warnings.simplefilter("ignore", UserWarning)
            phi, theta, psi = pose.euler_deg("ZYZ")
        rows.append({"method": name, "recommended": name == calibration.get("method"), "tx_m": tx, "ty_m": ty,
                     "tz_m": tz, "roll_deg": roll, "pitch_deg": pitch, "yaw_deg": yaw, "phi_deg": phi,
                     "theta_deg": theta, "psi_deg": psi, "rms_reprojection_px": result.get("rms_reprojection_px"),
                     "poses_used": _count(result.get("poses_used"))})
    return pd.DataFrame(rows)


def _count(value):
    return len(value) if isinstance(value, (list, tuple)) else value


def headline(s: SessionResults) -> dict:
    """The index page's numbers for one session; None where not available."""
    statuses = frame_statuses(s.table("frames.csv"))
    out = {"session": s.name, "kind": s.kind, "frames_ok": None, "frames_rejected": None, "camera_in_base_m": None,
           "rotation_deg": None, "sigma_translation_mm": None, "sigma_rotation_deg": None, "err_tot_mm": None,
           "poses_rejected": None}
    if statuses is not None:
        ok = int(statuses.loc[statuses["status"] == "ok", "frames"].sum())
        out.update(frames_ok=ok, frames_rejected=int(statuses["frames"].sum()) - ok)
    calibration = s.calibration
    if calibration:
        pose = Transform.from_matrix(calibration["camera_in_base"], "camera", "base")
        sigma = calibration.get("uncertainty") or {}
        out.update(camera_in_base_m=pose.translation_m.tolist(), rotation_deg=pose.euler_deg("xyz").tolist(),
                   sigma_translation_mm=sigma.get("translation_mm"), sigma_rotation_deg=sigma.get("rotation_deg"),
                   poses_rejected=len(calibration.get("poses_rejected") or []))
    incremental = s.table("incremental.csv")
    if incremental is not None and len(incremental) and "err_tot_m" in incremental:
        out["err_tot_mm"] = 1000 * float(incremental["err_tot_m"].iloc[-1])
    return out


def truth_accuracy(s: SessionResults, with_pose: bool = True) -> pd.DataFrame | None:
    """Errors against the simulator's truth.yaml / truth_dots.csv, where the session has them."""
    truth = s.truth
    if truth is None:
        return None
    rows = (_pose_accuracy(s, truth) if with_pose else []) + _position_accuracy(s, truth) + _dot_accuracy(s)
    return pd.DataFrame(rows, columns=["quantity", "error", "unit"]) if rows else None


def _pose_accuracy(s: SessionResults, truth: dict) -> list:
    calibration = s.calibration
    if not calibration or "camera_in_base" not in truth:
        return []
    true_pose = Transform.from_matrix(truth["camera_in_base"], "camera", "base")
    methods = calibration.get("methods") or {calibration.get("method", "result"): calibration}
    rows = []
    for name, result in methods.items():
        dt, da = true_pose.distance_to(Transform.from_matrix(result["camera_in_base"], "camera", "base"))
        rows += [(f"camera_in_base translation, {name}", dt * 1000, "mm"), (f"camera_in_base rotation, {name}", da, "deg")]
    return rows


def _position_accuracy(s: SessionResults, truth: dict) -> list:
    """Plate centre per pose (pose_positions.csv X,Y,Z) against the true plate_in_camera."""
    positions = s.table("pose_positions.csv")
    poses = truth.get("poses") or {}
    if positions is None or not {"pose", "X", "Y", "Z"} <= set(positions.columns):
        return []
    errors = [np.linalg.norm(np.array(poses[p]["plate_in_camera"])[:3, 3] - row)
              for p, row in zip(positions["pose"], positions[["X", "Y", "Z"]].to_numpy(float))
              if p in poses and "plate_in_camera" in poses[p]]
    if not errors:
        return []
    return [("plate centre in camera, median over poses", float(np.median(errors)) * 1000, "mm"),
            ("plate centre in camera, worst pose", float(np.max(errors)) * 1000, "mm")]


def _dot_accuracy(s: SessionResults) -> list:
    """Dot pixels of accepted frames against truth_dots.csv (visible dots only)."""
    frames, truth = s.table("frames.csv"), read_csv(s.raw_dir / "truth_dots.csv")
    if frames is None or truth is None or "status" not in frames:
        return []
    merged = frames[frames["status"] == "ok"].merge(truth, on="frame", suffixes=("", "_true"))
    errors = []
    for i in range(1, 5):
        cols = [f"u{i}", f"v{i}", f"u{i}_true", f"v{i}_true"]
        if not set(cols) <= set(merged.columns):
            return []
        visible = merged.get(f"visible{i}", pd.Series(1, index=merged.index)) != 0
        d = merged.loc[visible, cols].to_numpy(float)
        errors.append(np.hypot(d[:, 0] - d[:, 2], d[:, 1] - d[:, 3]))
    errors = np.concatenate(errors)
    if not len(errors):
        return []
    return [("dot centre, median over accepted frames", float(np.median(errors)), "px"),
            ("dot centre, 95th percentile", float(np.percentile(errors, 95)), "px")]


def escape(value) -> str:
    return html.escape(str(value), quote=True)


# --- notebook display: one call per report section -------------------------------------------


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
    return (f'<figure><h4>{title}</h4><img alt="{title}" style="max-width:100%" src="data:image/png;base64,{data}">'
            f"<figcaption>{caption}</figcaption></figure>")


STUDY_DIR = "plan_study"  # results/plan_study/: the simulated planner study (docs/planning.md)


def study_check_table(headline: dict) -> pd.DataFrame:
    """The study's check (``headline.json``): planner after 8 poses against random after 17, medians."""
    rows = []
    for error, check in headline["check"].items():
        planner, random = check["planner_8"], check["random_17"]
        low, high = check.get("ratio_95", (np.nan, np.nan))
        rows.append({"true error": error, "planner, 8 poses": planner, "random, 17 poses": random,
                     "ratio": planner / random, "ratio, 95 % over seeds": f"{low:.2f}–{high:.2f}",
                     "seeds where the planner is better": check.get("seeds_planner_better", np.nan),
                     "planner no worse": "yes" if check["no_worse"] else "NO"})
    return pd.DataFrame(rows)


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
    show_table(None if headline is None else study_check_table(headline),
               f"Planner after 8 poses against random after 17, median over {headline['seeds'] if headline else '?'} seeds")
    show_table(read_csv(folder / "tables" / "plan_study.csv"),
               "True error of camera_in_base by strategy and number of poses (tables/plan_study.csv)", folded=True)


@_shows_problems
def show_headline(s: SessionResults) -> None:
    h = headline(s)
    rows = [(k, _fmt(v)) for k, v in h.items() if k != "session"]
    show_table(pd.DataFrame(rows, columns=["", "value"]), f"Session {s.name}")


@_shows_problems
def show_result(s: SessionResults) -> None:
    calibration = s.calibration
    if not calibration:
        show_missing("camera_in_base (calibration sessions only)")
        return
    show_table(camera_pose_table(calibration), "camera_in_base per method (metres, degrees)")
    unc = calibration.get("uncertainty") or {}
    show_table(pd.DataFrame({"component": ["x", "y", "z"], "translation_mm (1σ)": unc.get("translation_mm"),
                             "rotation_deg (1σ)": unc.get("rotation_deg")}) if unc else None,
               "Uncertainty of the recommended estimate")


@_shows_problems
def show_rejections(s: SessionResults) -> None:
    show_table(frame_statuses(s.table("frames.csv")), "Frames per status (frames.csv)")
    poses = s.table("detection_poses.csv")
    show_table(poses[poses["status"] != "ok"] if poses is not None and "status" in poses else None,
               "Poses given up during detection (detection_poses.csv)")
    calibration = s.calibration
    show_table(pd.DataFrame(calibration.get("poses_rejected") or [], columns=["pose", "reason"]) if calibration else None,
               "Poses rejected by the calibration (calibration.json)")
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
        from .calibrate.accuracy import BOUNDS, accuracy_table

        show_table(accuracy_table(accuracy), "camera_in_base against truth, beside the ideal estimators (accuracy.json)")
        _display_html("".join(_ratio_html(accuracy, name, label) for name, label in BOUNDS.items()))
    show_table(truth_accuracy(s, with_pose=not accuracy), "Accuracy against the simulator's truth")


def _ratio_html(accuracy: dict, name: str, label: str) -> str:
    """The recommended estimate's true error over one ideal bound's RMS; nothing for a bound the
    document lacks (accuracy.json written before the bound existed)."""
    ratio = accuracy.get(f"recommended_over_{name}")
    if ratio is None:
        return ""
    floor = accuracy.get(name, {}).get("noise", {}).get("floor_px")
    return (f"<p>Recommended estimate over the {escape(label)} bound (per-pose floor {escape(_fmt(floor))} px): "
            f"translation {escape(_fmt(ratio.get('translation')))}, rotation {escape(_fmt(ratio.get('rotation')))}.</p>")


def _fmt(value) -> str:
    if value is None:
        return NOT_AVAILABLE
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(_fmt(v) for v in value)
    if isinstance(value, dict):
        return "; ".join(f"{k}: {_fmt(v)}" for k, v in value.items())
    return str(value)


# --- results/index.html -----------------------------------------------------------------------

_INDEX_COLUMNS = [("kind", "kind"), ("frames_ok", "frames used"), ("frames_rejected", "frames rejected"),
                  ("camera_in_base_m", "camera position in base (m)"),
                  ("rotation_deg", "camera roll, pitch, yaw (deg)"), ("sigma_translation_mm", "1σ x, y, z (mm)"),
                  ("sigma_rotation_deg", "1σ angles (deg)"), ("err_tot_mm", "err_tot (mm)"),
                  ("poses_rejected", "poses rejected")]
_STYLE = ("body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
          "td,th{border:1px solid #bbb;padding:4px 8px;vertical-align:top}img{max-width:220px}")


_CALIBRATION_ONLY = {"camera_in_base_m", "rotation_deg", "sigma_translation_mm", "sigma_rotation_deg", "err_tot_mm",
                     "poses_rejected"}


def _cell(h: dict, key: str) -> str:
    """A static session has no calibration of its own: its calibration columns read "—"."""
    return "—" if h[key] is None and key in _CALIBRATION_ONLY and h["kind"] == "static" else _fmt(h[key])


def headline_figure(s: SessionResults) -> str | None:
    """The first figure of the latest stage that has one (path relative to the session folder)."""
    for _, entries in reversed(manifests(s.results_dir)):
        for entry in entries:
            if (s.results_dir / entry["file"]).is_file():
                return entry["file"]
    return None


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
    items = "".join(f"<li>[{escape(p.stage)}] <code>{escape(p.file)}</code>"
                    f"{'' if p.row is None else f', row {p.row}'}: {escape(p.message)}</li>" for p in problems)
    return f"<ul>{items}</ul>"


def _index_row(s: SessionResults) -> str:
    from urllib.parse import quote

    state = session_state(s)
    link = f'<a href="{escape(quote(f"{s.name}/report.html"))}">'
    if state.failed:
        older = f" ({link}previous report</a>)" if state.has_report else ""
        return (f"<tr><td>{escape(s.name)}</td><td colspan=\"{len(_INDEX_COLUMNS) + 1}\">"
                f"no report: failed at {escape(state.failed)}{older}{problems_html(state.problems)}</td></tr>")
    if state.has_report:
        name = f"{link}{escape(s.name)}</a>"
    else:
        name = f"{escape(s.name)}<br><em>{'no report yet' if state.has_results else 'not run yet'}</em>"
    try:
        h, figure = headline(s), headline_figure(s)
    except SessionError as exc:
        return f'<tr><td>{name}</td><td colspan="{len(_INDEX_COLUMNS) + 1}">problem: {escape(exc)}</td></tr>'
    cells = "".join(f"<td>{escape(_cell(h, key))}</td>" for key, _ in _INDEX_COLUMNS)
    img = f'<img src="{escape(quote(f"{s.name}/{figure}"))}" alt="headline figure">' if figure else NOT_AVAILABLE
    return f"<tr><td>{name}</td>{cells}<td>{img}</td></tr>"


def index_html(sessions: list[SessionResults]) -> str:
    """The page linking every session's report with its headline numbers and figure; a session
    without a current report says why: the stage it failed at and its problems, or not run yet."""
    head = "".join(f"<th>{escape(label)}</th>" for _, label in _INDEX_COLUMNS)
    rows = "".join(_index_row(s) for s in sessions)
    return ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>spotcal results</title>"
            f"<style>{_STYLE}</style></head><body><h1>spotcal: calibration and validation sessions</h1>"
            f"<table><tr><th>session</th>{head}<th>headline figure</th></tr>{rows}</table>"
            "</body></html>\n")


# --- rendering: notebook (papermill) -> HTML (nbconvert) ----------------------------------------


KERNEL = "spotcal-python"


def execute_notebook(notebook, executed, parameters: dict, cwd=None) -> None:
    """Run a jupytext (.py) or .ipynb notebook with papermill, logging each cell as it runs.

    The kernel is this interpreter, declared in a temporary kernelspec put first on JUPYTER_PATH:
    a user's own "python3" kernel (another Python, without spotcal) is never picked instead.
    """
    import jupytext
    import papermill

    with tempfile.TemporaryDirectory() as tmp:
        source = Path(tmp) / (Path(notebook).stem + ".ipynb")  # a path, not a node: papermill records it
        jupytext.write(jupytext.read(str(notebook)), str(source))
        spec = Path(tmp) / "kernels" / KERNEL
        spec.mkdir(parents=True)
        argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
        (spec / "kernel.json").write_text(json.dumps({"argv": argv, "display_name": KERNEL, "language": "python"}))
        before = os.environ.get("JUPYTER_PATH")
        os.environ["JUPYTER_PATH"] = os.pathsep.join(filter(None, [tmp, before]))
        try:
            papermill.execute_notebook(str(source), str(executed), parameters=parameters, kernel_name=KERNEL,
                                       progress_bar=False, log_output=True, cwd=None if cwd is None else str(cwd))
        finally:
            if before is None:
                os.environ.pop("JUPYTER_PATH")
            else:
                os.environ["JUPYTER_PATH"] = before


def render_html(executed, html_path) -> None:
    """The executed notebook as one self-contained HTML page, without the code cells."""
    import nbformat
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(exclude_input=True, exclude_input_prompt=True, exclude_output_prompt=True)
    notebook = nbformat.read(str(executed), as_version=4)
    session = notebook.metadata.get("papermill", {}).get("parameters", {}).get("session", "")
    body, _ = exporter.from_notebook_node(notebook, resources={"metadata": {"name": f"spotcal lab report {session}"}})
    io.write_text(html_path, body)


def write_index(path, sessions: list[str], results_dir, raw_dir) -> None:
    io.write_text(path, index_html([SessionResults.of(n, results_dir, raw_dir) for n in sessions]))
