"""The plan stage's files for the report: a session's convergence figure, and the simulated study's
``study.csv``, ``tables/plan_study.csv``, ``headline.json`` and figure (results/plan_study/)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..core.figures import Manifest
from ..core.io import write_json
from ..core.tables import write_csv
from .planner import Target
from .plots import plot_convergence, plot_study

CONVERGENCE_PLOT = "plots/plan_convergence.png"
STUDY_PLOT = "plots/plan_study.png"


def write_plan_figures(plan, target: Target, manifest_path) -> Path:
    """The predicted-1σ curve of the session's poses then the planned ones, and plan_figures.json."""
    manifest = Manifest(Path(manifest_path).parent)
    sensor = plan.sources.get("sensor", "camera_in_base")
    figure = plot_convergence(plan.curve, target, len(plan.session_effector_in_base), plan.enough_at, sensor)
    manifest.add(
        figure,
        CONVERGENCE_PLOT,
        f"Predicted 1σ of {sensor}: the session's poses, then the planned ones",
        f"Predicted from the calibration's noise model ({plan.sources['noise']}) at {sensor} from "
        f"{plan.sources['camera_in_base']}; dashed: the stopping rule's target "
        f"({target.translation_mm:g} mm, {target.rotation_deg:g} deg per component).",
    )
    return manifest.write(manifest_path)


def write_study(
    results: pd.DataFrame, summary: pd.DataFrame, headline: dict, table, headline_json, plot, manifest_path
) -> Path:
    """The study's files: every seed's rows (study.csv beside the manifest), the summary table, the
    headline, the figure at ``plot`` and plan_study_figures.json."""
    manifest = Manifest(Path(manifest_path).parent)
    write_csv(manifest.folder / "study.csv", results)
    write_csv(table, summary)
    write_json(headline_json, headline)
    noise = headline["noise"]
    origin = "measured from rendered and detected frames" if headline["measured"] else "given"
    manifest.add(
        plot_study(summary),
        Path(plot).relative_to(manifest.folder).as_posix(),
        "Planned poses against random and hand-chosen ones (simulated study)",
        f"True error of camera_in_base against the number of poses: median and quartiles over "
        f"{headline['seeds']} seeds; dot-pixel simulation, detection noise {noise['pixel_px']:.3g} px per "
        f"frame and {noise['floor_px']:.3g} px per pose ({origin}), "
        "the simulator's robot repeatability, fitted by the recommended estimator "
        "(docs/planning.md). Dotted: random poses after 17.",
    )
    return manifest.write(manifest_path)
