"""Figures of the thesis analysis (each returns a Figure): Fig. 22–25 and Table 2."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..core.transforms import Transform
from .metrics import RPY, TRANSLATION, ZYZ, drift

MM = 1e3


def plot_positions(centres_in_base_m, camera_in_base: Transform) -> plt.Figure:
    """Fig. 22: plate centres in the base frame, the robot base (square) and the camera (triangle)."""
    fig = plt.figure(figsize=(7, 6), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    c = np.asarray(centres_in_base_m)
    ax.plot(c[:, 0], c[:, 1], c[:, 2], "o", mfc="none", label="plate centres")
    ax.plot([0], [0], [0], "s", ms=9, label="robot base")
    cam = camera_in_base.translation_m
    ax.plot([cam[0]], [cam[1]], [cam[2]], "^", ms=10, label="camera")
    axis = camera_in_base.rotation[:, 2] * 0.3
    ax.plot([cam[0], cam[0] + axis[0]], [cam[1], cam[1] + axis[1]], [cam[2], cam[2] + axis[2]], "k-", lw=1)
    ax.set(title="Measurement positions in the base frame")
    ax.locator_params(nbins=5)  # a 3-D axis fits fewer tick labels than a flat one before they meet its label
    for name in "xyz":  # the labels clear the tick labels, which a 3-D axis draws obliquely
        getattr(ax, f"set_{name}label")(f"{name} [m]", labelpad=12)
    ax.legend()
    return fig


def plot_drift(incremental: pd.DataFrame) -> plt.Figure:
    """Fig. 23: |i − i0| of translation and Euler angles against the number of poses."""
    d = drift(incremental)
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True, layout="constrained")
    for ax, columns, scale, unit in (
        (axes[0], TRANSLATION, MM, "mm"),
        (axes[1], ZYZ, 1, "deg"),
        (axes[2], RPY, 1, "deg"),
    ):
        for column, marker in zip(columns, ("o", "*", "s")):
            ax.plot(d["poses"], d[column] * scale, marker + "-", label=column.rsplit("_", 1)[0])
        ax.set(ylabel=f"|i − i0| [{unit}]")
        ax.legend(ncol=3)
    axes[1].set_title("Euler ZYZ (φ, θ, ψ)")
    axes[2].set_title("roll-pitch-yaw")
    axes[0].set_title("translation")
    axes[2].set(xlabel="poses used")
    return fig


def plot_errors(incremental: pd.DataFrame) -> plt.Figure:
    """Fig. 24: err_curr (circles) and err_tot (crosses) per step."""
    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    ax.plot(incremental["step"], incremental["err_curr_m"] * MM, "o-", label="err_curr")
    ax.plot(incremental["step"], incremental["err_tot_m"] * MM, "x-", label="err_tot")
    ax.set(xlabel="step j", ylabel="mean Δp [mm]", title="Errors during the calibration (Table 1)")
    ax.legend()
    return fig


def plot_error_vs_position(table: pd.DataFrame) -> plt.Figure:
    """Fig. 25: Δp against the localised C_z (top), C_x (left) and C_y (right)."""
    fig = plt.figure(figsize=(8, 7), layout="constrained")
    grid = fig.add_gridspec(2, 2)
    for spec, axis in ((grid[0, :], "z"), (grid[1, 0], "x"), (grid[1, 1], "y")):
        ax = fig.add_subplot(spec)
        ax.plot(table[f"c{axis}_m"], table["dp_m"] * MM, "o")
        ax.set(xlabel=f"C_{axis} [m]", ylabel="Δp [mm]")
    return fig


def plot_dot_search(table: pd.DataFrame, calibration_session: str) -> plt.Figure:
    """Table 2: δp of every point (measured − computed in base) per axis, and its length."""
    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    width = 0.25
    x = np.arange(len(table))
    for k, axis in enumerate("xyz"):
        ax.bar(x + (k - 1) * width, table[f"d{axis}_m"] * MM, width, label=f"δ{axis}")
    ax.plot(x, table["dp_m"] * MM, "k_", ms=20, label="Δp")
    ax.set_xticks(x, [str(p) for p in table["pose"]])
    ax.axhline(0, color="k", lw=0.5)
    ax.set(
        xlabel="point (pose)",
        ylabel="G_p measured − computed [mm]",
        title=f"Dot search with the calibration of '{calibration_session}'",
    )
    ax.legend()
    return fig
