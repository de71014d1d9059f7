"""Figures of the intrinsics stage (each returns a Figure): the fit per view, and where in the
image the residuals lie."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np


def plot_view_rms(frames, rms_px, overall_px: float, title: str) -> plt.Figure:
    """Bars: RMS reprojection error of each view (frame), with the overall RMS."""
    fig, ax = plt.subplots(figsize=(8, 3.2), layout="constrained")
    ax.bar(range(len(frames)), rms_px, color="tab:blue")
    ax.axhline(overall_px, color="k", lw=1, ls="--", label=f"all points: {overall_px:.3f} px")
    ax.set_xticks(range(len(frames)), [str(f) for f in frames], fontsize=7, rotation=90 if len(frames) > 30 else 0)
    ax.set_xlabel("frame")
    ax.set_ylabel("RMS reprojection error [px]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    return fig


CELLS = 12  # across the image's width, for the mean residual per cell
MIN_PER_CELL = 5  # fewer points make a cell's mean mostly noise (unless no cell has more)


def mean_residual_per_cell(pixels_px: np.ndarray, residuals_px: np.ndarray, size):
    """Cell centres (K, 2), mean residuals (K, 2) and point counts (K,) of the cells with `MIN_PER_CELL` points
    (all cells, where none has that many)."""
    width, height = size
    cell = width / CELLS
    index = np.floor(pixels_px / cell).astype(int)
    keys, inverse, counts = np.unique(index, axis=0, return_inverse=True, return_counts=True)
    sums = np.zeros((len(keys), 2))
    np.add.at(sums, inverse.ravel(), residuals_px)
    full = counts >= min(MIN_PER_CELL, counts.max())
    return (keys[full] + 0.5) * cell, sums[full] / counts[full, None], counts[full]


def plot_residuals(pixels_px: np.ndarray, residuals_px: np.ndarray, size, title: str) -> plt.Figure:
    """The mean residual of the points in each cell of the image, as an arrow, scaled up: a lens model
    that fits leaves noise only (no swirl, no growth towards the corners)."""
    width, height = size
    centres, mean, counts = mean_residual_per_cell(pixels_px, residuals_px, size)
    length = np.linalg.norm(mean, axis=1)
    scale = 0.6 * width / CELLS / max(float(length.max()), 1e-9)
    fig, ax = plt.subplots(figsize=(7, 7 * height / width + 0.6), layout="constrained")
    ax.plot(pixels_px[:, 0], pixels_px[:, 1], ",", color="0.8")
    arrows = ax.quiver(
        centres[:, 0],
        centres[:, 1],
        mean[:, 0] * scale,
        mean[:, 1] * scale,
        length,
        angles="xy",
        scale_units="xy",
        scale=1,
        cmap="viridis",
        width=0.004,
    )
    fig.colorbar(arrows, ax=ax, shrink=0.7, label="mean residual [px]")
    ax.set_xlim(0, width)
    ax.set_ylim(height, 0)
    ax.set_aspect("equal")
    ax.set_xlabel("u [px]")
    ax.set_ylabel("v [px]")
    ax.set_title(
        f"{title}\n(mean per cell of {width / CELLS:.0f} px, arrows {scale:.0f}x; "
        f"RMS of all residuals {np.sqrt(np.mean(np.sum(residuals_px**2, axis=1))):.3f} px)",
        fontsize=10,
    )
    return fig
