"""Figures of the localise stage: thesis Fig. 13-18 and the accuracy against truth (each returns a Figure)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..core.labels import label
from .tables import DOTS

MARKERS = dict(zip(DOTS, ("o", "s", "^", "x")))  # thesis: one symbol per dot
MM = 1e3


def plot_scatter(table: pd.DataFrame, title: str) -> plt.Figure:
    """Fig. 13: z (top, larger) and x, y (below) of each dot around its mean, per frame."""
    fig = plt.figure(figsize=(8, 7), layout="constrained")
    grid = fig.add_gridspec(2, 2, height_ratios=(1.4, 1))
    axes = {"z": fig.add_subplot(grid[0, :]), "x": fig.add_subplot(grid[1, 0]), "y": fig.add_subplot(grid[1, 1])}
    for axis, ax in axes.items():
        for dot, group in table.groupby("dot"):
            ax.plot(np.arange(len(group)) + 1, group[f"d{axis}_m"] * MM, MARKERS[dot], ls="none", label=f"dot {dot}")
        ax.axhline(0, color="k", lw=0.5)
        ax.set(xlabel="frame", ylabel=f"{axis} − mean [mm]")
    axes["z"].legend(ncol=4)
    axes["z"].set_title(title)
    fig.align_ylabels([axes["z"], axes["x"]])
    return fig


def plot_running_mean(table: pd.DataFrame, title: str) -> plt.Figure:
    """Fig. 14-16: running eq. 34 mean of z minus the final one; dots as symbols, centre as a line."""
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    for dot in DOTS:
        ax.plot(table["frames"], table[f"dz{dot}_m"] * MM, MARKERS[dot], ls="none", label=f"dot {dot}")
    ax.plot(table["frames"], table["dz_centre_m"] * MM, "k-", label="centre")
    ax.axhline(0, color="k", lw=0.5)
    ax.set(xlabel="frames averaged", ylabel="weighted mean z − final [mm]", title=title)
    ax.legend(ncol=5)
    return fig


def plot_height(table: pd.DataFrame, title: str) -> plt.Figure:
    """Fig. 17: measured decrease of z against the true rise of the plate, and their difference."""
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4.5), layout="constrained")
    h = table["height_m"] * MM
    left.plot(h, h, "k-", label="true change")
    right.axhline(0, color="k", lw=0.5)
    for dot in DOTS:
        dz = table[f"dz{dot}_m"] * MM
        left.plot(h, dz, MARKERS[dot], ls="none", label=f"dot {dot}")
        right.plot(h, dz - h, MARKERS[dot], ls="none", label=f"dot {dot}")
    right.plot(h, table["dZ_m"] * MM - h, "k-", label="centre")
    left.set(xlabel="plate raised by [mm]", ylabel="measured decrease of z [mm]")
    right.set(xlabel="plate raised by [mm]", ylabel="measured − true [mm]")
    left.legend()
    right.legend(ncol=2)
    fig.suptitle(title)
    return fig


def plot_tilt(table: pd.DataFrame, title: str) -> plt.Figure:
    """Fig. 18: measured tilt and rise of opposite dots against the true tilt."""
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4.5), layout="constrained")
    deg = np.degrees(table["tilt_rad"])
    left.plot(deg, deg, "k-", label="true")
    left.plot(deg, np.degrees(table["tilt_measured_rad"]), "o", label="measured (plate normal)")
    left.set(xlabel="true tilt [deg]", ylabel="tilt [deg]")
    left.legend()
    right.plot(deg, table["rise_expected_m"] * MM, "k-", label="a√2·sin(tilt)")
    right.plot(deg, table["rise13_m"] * MM, "+", label="z3 − z1")
    right.plot(deg, table["rise24_m"] * MM, "o", mfc="none", label="z4 − z2")
    right.plot(deg, table["rise_m"] * MM, "s", mfc="none", label="steepest rise")
    right.set(xlabel="true tilt [deg]", ylabel="change of height difference [mm]")
    right.legend()
    fig.suptitle(title)
    return fig


def plot_accuracy(pose_errors: pd.DataFrame, title: str) -> plt.Figure:
    """Mean dot error and centre error per pose against distance, one line per method."""
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5), sharex=True, layout="constrained")
    for method, group in pose_errors.groupby("method", sort=True):
        left.plot(group["distance_m"], group["err_dots_mm"], "o-", label=label(method))
        right.plot(group["distance_m"], group["err_centre_mm"], "o-", label=label(method))
    left.set(xlabel="plate–camera distance [m]", ylabel="mean dot error [mm]", yscale="log")
    right.set(xlabel="plate–camera distance [m]", ylabel="centre error [mm]", yscale="log")
    fig.legend(*left.get_legend_handles_labels(), loc="outside lower center", ncols=3, fontsize="small")
    fig.suptitle(title)
    return fig
