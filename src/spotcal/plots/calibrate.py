"""Figures and tables of the calibrate stage: thesis Fig. 22–25 and Table 1."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..io import write_csv, write_json
from ..metrics import RPY, TRANSLATION, ZYZ, drift, error_vs_position
from ..transforms import Transform
from . import save_figure

MM = 1e3
THESIS_METHOD = "method3_centres_pnp"


def positions_plot(centres_in_base_m, camera_in_base: Transform, path) -> None:
    """Fig. 22: plate centres in the base frame, the robot base (square) and the camera (triangle)."""
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    c = np.asarray(centres_in_base_m)
    ax.plot(c[:, 0], c[:, 1], c[:, 2], "o", mfc="none", label="plate centres")
    ax.plot([0], [0], [0], "s", ms=9, label="robot base")
    cam = camera_in_base.translation_m
    ax.plot([cam[0]], [cam[1]], [cam[2]], "^", ms=10, label="camera")
    axis = camera_in_base.rotation[:, 2] * 0.3
    ax.plot([cam[0], cam[0] + axis[0]], [cam[1], cam[1] + axis[1]], [cam[2], cam[2] + axis[2]], "k-", lw=1)
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", title="Measurement positions in the base frame")
    ax.legend()
    save_figure(fig, path)


def drift_plot(incremental: pd.DataFrame, path) -> None:
    """Fig. 23: |i − i0| of translation and Euler angles against the number of poses."""
    d = drift(incremental)
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for ax, columns, scale, unit in ((axes[0], TRANSLATION, MM, "mm"), (axes[1], ZYZ, 1, "deg"), (axes[2], RPY, 1, "deg")):
        for column, marker in zip(columns, ("o", "*", "s")):
            ax.plot(d["poses"], d[column] * scale, marker + "-", label=column.rsplit("_", 1)[0])
        ax.set(ylabel=f"|i − i0| [{unit}]")
        ax.legend(ncol=3)
    axes[1].set_title("Euler ZYZ (φ, θ, ψ)")
    axes[2].set_title("roll-pitch-yaw")
    axes[0].set_title("translation")
    axes[2].set(xlabel="poses used")
    save_figure(fig, path)


def errors_plot(incremental: pd.DataFrame, path) -> None:
    """Fig. 24: err_curr (circles) and err_tot (crosses) per step."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(incremental["step"], incremental["err_curr_m"] * MM, "o-", label="err_curr")
    ax.plot(incremental["step"], incremental["err_tot_m"] * MM, "x-", label="err_tot")
    ax.set(xlabel="step j", ylabel="mean Δp [mm]", title="Errors during the calibration (Table 1)")
    ax.legend()
    save_figure(fig, path)


def error_vs_position_plot(table: pd.DataFrame, path) -> None:
    """Fig. 25: Δp against the localised C_z (top), C_x (left) and C_y (right)."""
    fig = plt.figure(figsize=(8, 7))
    grid = fig.add_gridspec(2, 2)
    for spec, axis in ((grid[0, :], "z"), (grid[1, 0], "x"), (grid[1, 1], "y")):
        ax = fig.add_subplot(spec)
        ax.plot(table[f"c{axis}_m"], table["dp_m"] * MM, "o")
        ax.set(xlabel=f"C_{axis} [m]", ylabel="Δp [mm]")
    save_figure(fig, path)


def figure_outputs(calibration: dict, incremental: pd.DataFrame, poses, centre_in_camera_m, centres_in_base_m, out) -> Path:
    """Fig. 22–25 under plots/, Table 1 and the Fig. 25 values under tables/, and calibrate_figures.json."""
    out = Path(out)
    best = Transform.from_matrix(calibration["camera_in_base"], "camera", "base")
    thesis = Transform.from_matrix(calibration["methods"][THESIS_METHOD]["camera_in_base"], "camera", "base")
    positions_plot(centres_in_base_m, best, out / "plots" / "fig22_positions.png")
    drift_plot(incremental, out / "plots" / "fig23_drift.png")
    errors_plot(incremental, out / "plots" / "fig24_errors.png")
    by_position = error_vs_position(thesis, poses, centre_in_camera_m, centres_in_base_m)
    error_vs_position_plot(by_position, out / "plots" / "fig25_error_vs_position.png")
    write_csv(out / "tables" / "table1_errors.csv", incremental[["step", "poses", "err_curr_m", "err_tot_m"]])
    write_csv(out / "tables" / "fig25_error_vs_position.csv", by_position)
    manifest = [
        {"file": "plots/fig22_positions.png", "title": "Fig. 22: measurement positions",
         "caption": "Plate centres in the base frame (robot readings), the robot base at the origin and the "
                    "recommended camera position with its optical axis."},
        {"file": "plots/fig23_drift.png", "title": "Fig. 23: change of the calibration during the process",
         "caption": "|i − i0| of method 3's translation and Euler angles (ZYZ, and roll-pitch-yaw) against "
                    "the number of poses, i0 the value after the 4th pose."},
        {"file": "plots/fig24_errors.png", "title": "Fig. 24 / Table 1: errors per step",
         "caption": "err_curr: mean Δp (eq. 35) over the pairs used at step j; err_tot: over all pairs, "
                    "with method 3's matrix of step j."},
        {"file": "plots/fig25_error_vs_position.png", "title": "Fig. 25: error against position",
         "caption": "Δp of every pose with method 3's final matrix against the localised C_z, C_x, C_y."},
    ]
    return write_json(out / "calibrate_figures.json", manifest)


def dot_search_outputs(table: pd.DataFrame, calibration_session: str, out) -> Path:
    """Table 2 under tables/, δp per point under plots/, and dot_search_figures.json."""
    out = Path(out)
    write_csv(out / "tables" / "table2_dot_search.csv", table)
    fig, ax = plt.subplots(figsize=(7, 4))
    width = 0.25
    x = np.arange(len(table))
    for k, axis in enumerate("xyz"):
        ax.bar(x + (k - 1) * width, table[f"d{axis}_m"] * MM, width, label=f"δ{axis}")
    ax.plot(x, table["dp_m"] * MM, "k_", ms=20, label="Δp")
    ax.set_xticks(x, [f"pose {p}" for p in table["pose"]])
    ax.axhline(0, color="k", lw=0.5)
    ax.set(ylabel="G_p measured − computed [mm]", title=f"Dot search with the calibration of '{calibration_session}'")
    ax.legend()
    save_figure(fig, out / "plots" / "table2_dot_search.png")
    manifest = [{"file": "plots/table2_dot_search.png", "title": "Table 2: dot search",
                 "caption": f"Points localised in the camera frame, mapped to base with camera_in_base of "
                            f"'{calibration_session}', against the same points measured in base (δp = measured − computed)."}]
    return write_json(out / "dot_search_figures.json", manifest)
