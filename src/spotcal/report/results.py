"""A session's results as the lab report and the index page read them (docs/outputs.md).

Everything here tolerates missing inputs: a stage that has not run (or does not apply to the
session's kind) shows as "not available" instead of failing the report. Every piece of text that
comes from an input file is HTML-escaped (`escape`) before it reaches a page.
"""

from __future__ import annotations

import html
import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from ..core import io
from ..core.errors import SessionError
from ..core.io import read_yaml
from ..core.labels import label
from ..export.answer import SENSOR_KEYS, sensor_pose
from ..session.limits import MAX_TRUTH_BYTES, MAX_TRUTH_VALUES
from ..session.outline import Outline, outline, usable_file

# The order in which stage manifests appear in the report (thesis order); others follow by name.
STAGE_ORDER = ("detect", "intrinsics", "calibrate", "thesis", "plan")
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
    def accuracy(self) -> dict | None:
        """Every method's true error against the session's truth (calibration.json's ``accuracy``)."""
        return (self.calibration or {}).get("accuracy")

    @property
    def truth(self) -> dict | None:
        """truth.yaml where it is a regular file inside the raw session (`outline.usable_file`)."""
        if not usable_file(self.raw_dir, "truth.yaml"):
            return None
        return read_yaml(self.raw_dir / "truth.yaml", MAX_TRUTH_BYTES, MAX_TRUTH_VALUES)

    @cached_property
    def outline(self) -> Outline:
        """What decides the session's jobs, hence its report's sections (`spotcal.session.outline`);
        read once a report (the raw session does not change while it is written)."""
        return outline(self.raw_dir)

    @property
    def kind(self) -> str:
        found = self.outline
        return f"unknown ({found.settings_problem})" if found.settings_problem else found.kind


def frame_statuses(frames: pd.DataFrame | None) -> pd.DataFrame | None:
    """Frames per status (``ok`` first, then reasons by count), from frames.csv."""
    if frames is None or "status" not in frames:
        return None
    counts = frames["status"].fillna("unknown").value_counts()
    order = sorted(counts.index, key=lambda s: (s != "ok", -counts[s], s))
    return pd.DataFrame({"status": order, "frames": [int(counts[s]) for s in order]})


# camera_pose_table's numbers at the scale methods differ by: 0.01 mm, 0.001°, 0.01 px.
MM_PLACES, DEG_PLACES, PX_PLACES = 2, 3, 2
RECOMMENDED = "✓"
MISSING = "—"  # a number a method does not have (a closed form has no held-out error of its own)


def camera_pose_table(calibration: dict) -> pd.DataFrame:
    """The camera's pose (camera_in_base, or camera_in_effector of an eye-in-hand session) of every
    method as the report shows it, every cell text: the method's name for readers, ✓ for the
    recommended one, translation (mm), roll-pitch-yaw (deg), how far each is from the recommended
    estimate, its reprojection RMS and held-out median (px) and its poses. No ZYZ angles: at a
    camera looking straight down (θ = 180°) φ and ψ jump freely."""
    rows = []
    methods = calibration.get("methods") or {calibration.get("method", "result"): calibration}
    recommended = sensor_pose(calibration)
    for name, result in methods.items():
        pose = sensor_pose(result)
        shift_m, turn_deg = recommended.distance_to(pose)
        rows.append(
            {
                "method": label(name),
                "recommended": RECOMMENDED if name == calibration.get("method") else "",
                **dict(zip(("x (mm)", "y (mm)", "z (mm)"), _numbers(pose.translation_m * 1e3, MM_PLACES))),
                **dict(zip(("roll (°)", "pitch (°)", "yaw (°)"), _numbers(pose.euler_deg("xyz"), DEG_PLACES))),
                "from the recommended (mm)": _number(shift_m * 1e3, MM_PLACES),
                "from the recommended (°)": _number(turn_deg, DEG_PLACES),
                "reprojection RMS (px)": _number(result.get("rms_reprojection_px"), PX_PLACES),
                "held-out median (px)": _number((result.get("validation") or {}).get("loo_px_median"), PX_PLACES),
                "poses used": _number(_count(result.get("poses_used")), 0),
            }
        )
    return pd.DataFrame(rows)


def _number(value, places: int) -> str:
    """A table's number as text at ``places`` decimals, never "-0.00"; `MISSING` for none."""
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return MISSING
    return f"{round(float(value), places) + 0.0:.{places}f}"


def _numbers(values, places: int) -> list[str]:
    return [_number(v, places) for v in values]


def _count(value):
    return len(value) if isinstance(value, (list, tuple)) else value


def headline(s: SessionResults) -> dict:
    """The index page's numbers for one session; None where not available."""
    statuses = frame_statuses(s.table("frames.csv"))
    out = {
        "session": s.name,
        "kind": s.kind,
        "frames_ok": None,
        "frames_rejected": None,
        "camera_pose": None,
        "camera_position_m": None,
        "rotation_deg": None,
        "sigma_translation_mm": None,
        "sigma_rotation_deg": None,
        "loo_px": None,
        "loo_mm": None,
        "err_tot_mm": None,
        "poses_rejected": None,
        "dot_search_mm": dot_search_mm(s),
        "warnings": None,
    }
    if statuses is not None:
        ok = int(statuses.loc[statuses["status"] == "ok", "frames"].sum())
        out.update(frames_ok=ok, frames_rejected=int(statuses["frames"].sum()) - ok)
    calibration = s.calibration
    if calibration:
        pose = sensor_pose(calibration)
        sigma = calibration.get("uncertainty") or {}
        validation = calibration.get("validation") or {}
        out.update(
            camera_pose=pose.name,
            camera_position_m=pose.translation_m.tolist(),
            loo_px=[validation.get("loo_px_median"), validation.get("loo_px_p95")] if validation else None,
            loo_mm=[validation.get("loo_mm_median"), validation.get("loo_mm_p95")] if validation else None,
            rotation_deg=pose.euler_deg("xyz").tolist(),
            sigma_translation_mm=sigma.get("translation_mm"),
            sigma_rotation_deg=sigma.get("rotation_deg"),
            poses_rejected=len(calibration.get("poses_rejected") or []),
            warnings=calibration.get("warnings"),
        )
    incremental = s.table("incremental.csv")
    if incremental is not None and len(incremental) and "err_tot_m" in incremental:
        out["err_tot_mm"] = 1000 * float(incremental["err_tot_m"].iloc[-1])
    return out


def dot_search_mm(s: SessionResults) -> list[float] | None:
    """A dot-search session's validation (thesis Table 2): median and largest Δp over its points, mm."""
    table = s.table("tables/table2_dot_search.csv")
    if table is None or "dp_m" not in table or table["dp_m"].isna().all():
        return None
    return [1000 * float(table["dp_m"].median()), 1000 * float(table["dp_m"].max())]


def truth_accuracy(s: SessionResults, with_pose: bool = True) -> pd.DataFrame | None:
    """Errors against the simulator's truth.yaml / truth_dots.csv, where the session has them."""
    truth = s.truth
    if truth is None:
        return None
    rows = (_pose_accuracy(s, truth) if with_pose else []) + _position_accuracy(s, truth) + _dot_accuracy(s)
    return pd.DataFrame(rows, columns=["quantity", "error", "unit"]) if rows else None


def _pose_accuracy(s: SessionResults, truth: dict) -> list:
    calibration = s.calibration
    if not calibration or not any(key in truth for key in SENSOR_KEYS):
        return []
    true_pose = sensor_pose(truth)
    methods = calibration.get("methods") or {calibration.get("method", "result"): calibration}
    rows = []
    for name, result in methods.items():
        dt, da = true_pose.distance_to(sensor_pose(result))
        rows += [
            (f"{true_pose.name} translation, {name}", dt * 1000, "mm"),
            (f"{true_pose.name} rotation, {name}", da, "deg"),
        ]
    return rows


def _position_accuracy(s: SessionResults, truth: dict) -> list:
    """Plate centre per pose (pose_positions.csv X,Y,Z) against the true plate_in_camera."""
    positions = s.table("pose_positions.csv")
    poses = truth.get("poses") or {}
    if positions is None or not {"pose", "X", "Y", "Z"} <= set(positions.columns):
        return []
    errors = [
        np.linalg.norm(np.array(poses[p]["plate_in_camera"])[:3, 3] - row)
        for p, row in zip(positions["pose"], positions[["X", "Y", "Z"]].to_numpy(float))
        if p in poses and "plate_in_camera" in poses[p]
    ]
    if not errors:
        return []
    return [
        ("plate centre in camera, median over poses", float(np.median(errors)) * 1000, "mm"),
        ("plate centre in camera, worst pose", float(np.max(errors)) * 1000, "mm"),
    ]


def _dot_accuracy(s: SessionResults) -> list:
    """Dot pixels of accepted frames against truth_dots.csv (visible dots only)."""
    usable = usable_file(s.raw_dir, "truth_dots.csv") and usable_file(s.raw_dir, "truth.yaml")
    frames, truth = s.table("frames.csv"), read_csv(s.raw_dir / "truth_dots.csv") if usable else None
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
    return [
        ("dot centre, median over accepted frames", float(np.median(errors)), "px"),
        ("dot centre, 95th percentile", float(np.percentile(errors, 95)), "px"),
    ]


def escape(value) -> str:
    return html.escape(str(value), quote=True)


def fmt(value) -> str:
    """A value as the pages print it: 4 significant digits, lists joined, None as not available."""
    if value is None:
        return NOT_AVAILABLE
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(fmt(v) for v in value)
    if isinstance(value, dict):
        return "; ".join(f"{k}: {fmt(v)}" for k, v in value.items())
    return str(value)


STUDY_DIR = "plan_study"  # results/plan_study/: the simulated planner study (docs/planning.md)


def study_check_table(headline: dict) -> pd.DataFrame:
    """The study's check (``headline.json``): planner after 8 poses against random after 17, medians."""
    rows = []
    for error, check in headline["check"].items():
        planner, random = check["planner_8"], check["random_17"]
        low, high = check.get("ratio_95", (np.nan, np.nan))
        rows.append(
            {
                "true error": error,
                "planner, 8 poses": planner,
                "random, 17 poses": random,
                "ratio": planner / random,
                "ratio, 95 % over seeds": f"{low:.2f}–{high:.2f}",
                "seeds where the planner is better": check.get("seeds_planner_better", np.nan),
                "planner no worse": "yes" if check["no_worse"] else "NO",
            }
        )
    return pd.DataFrame(rows)
