"""Figures of the detect stage (each returns a Figure): the steps of one frame's detection
(`spotcal.detect.testing`) and the frame status per pose."""

from __future__ import annotations

import textwrap

import cv2
import matplotlib.pyplot as plt
import numpy as np

from ..core.figures import DPI
from ..core.labels import label

ZOOMED = ("numbered dots",)  # a close-up of the plate: its dots are a few pixels wide
PANEL_IN = (4.4, 3.5)  # width, height of one step's panel (inches)


def plot_explanation(explanation, title: str = "") -> plt.Figure:
    """One panel per step image, the step notes in a panel underneath."""
    images = explanation.images
    cols = 3
    rows = max(1, -(-len(images) // cols))
    notes_in = 0.15 * len(explanation.notes) + 0.2
    width_in, height_in = PANEL_IN
    fig = plt.figure(figsize=(width_in * cols, height_in * rows + notes_in + 0.5), layout="constrained")
    grid = fig.add_gridspec(rows + 1, cols, height_ratios=[height_in] * rows + [notes_in])
    for k, (name, image) in enumerate(images.items()):
        ax = _blank(fig.add_subplot(grid[k // cols, k % cols]))
        if name in ZOOMED and explanation.zoom is not None:
            x0, y0, x1, y1 = explanation.zoom
            image = image[y0:y1, x0:x1]
            name += " (close-up)"
        _show(ax, image)
        ax.set_title(name, fontsize=9)
    text = _blank(fig.add_subplot(grid[rows, :]))
    notes = "\n".join(textwrap.fill(n, 160) for n in explanation.notes)
    text.text(0, 1, notes, fontsize=7, family="monospace", va="top", transform=text.transAxes)
    fig.suptitle(title or f"detection steps: {explanation.result.status}", fontsize=11)
    return fig


def _blank(ax):
    """``ax`` without frame, ticks or labels. Its x and y axis are hidden as well: with only
    ``axis("off")`` matplotlib still makes their ticks at every draw to place the title, about a
    fifth of the figure's time, for nothing it draws (the PNG is the same byte for byte)."""
    ax.axis("off")
    ax.xaxis.set_visible(False)
    ax.yaxis.set_visible(False)
    return ax


def _show(ax, image: np.ndarray, panel_in=PANEL_IN) -> None:
    """``image`` in its panel (``panel_in``: width, height, inches), first shrunk (pixel areas
    averaged) to at most the panel's pixels in the saved PNG: matplotlib would drop the other pixels
    anyway, after seconds of resampling and encoding full frames. The extent stays the frame's own pixels."""
    height, width = image.shape[:2]
    scale = min(1.0, panel_in[0] * DPI / width, panel_in[1] * DPI / height)
    if scale < 1.0:
        size = (max(1, round(width * scale)), max(1, round(height * scale)))
        image = cv2.resize(image, size, interpolation=cv2.INTER_AREA)
    grey = image.ndim == 2  # a mask: 0 and 255, shaded where the shrinking averages its edges
    ax.imshow(
        image,
        cmap="gray" if grey else None,
        vmin=0 if grey else None,
        vmax=255 if grey else None,
        interpolation="nearest",
        extent=(-0.5, width - 0.5, height - 0.5, -0.5),
    )


def plot_status(frames) -> plt.Figure:
    """Stacked bars: frames of each pose by detection status (frames.csv)."""
    counts = frames.groupby(["pose", "status"]).size().unstack(fill_value=0)
    order = sorted(counts.columns, key=lambda status: (status != "ok", status))  # ok first, if any
    counts = counts[order]
    fig, ax = plt.subplots(figsize=(8, 3.2), layout="constrained")
    bottom = None
    for status in counts.columns:
        ax.bar(range(len(counts)), counts[status], bottom=bottom, label=label(status))
        bottom = counts[status] if bottom is None else bottom + counts[status]
    ax.set_xticks(range(len(counts)), [str(p) for p in counts.index], fontsize=7)
    ax.set_xlabel("pose")
    ax.set_ylabel("frames")
    fig.legend(loc="outside upper center", fontsize=8, ncols=min(len(order), 5))
    return fig


LABELLED = 60  # boards with more points get only the grid's corners and the first row's direction labelled


def _labelled(ids, pattern) -> list[int]:
    if len(ids) <= LABELLED:
        return list(range(len(ids)))
    if pattern is None:
        return list(range(0, len(ids), max(1, len(ids) // LABELLED)))
    cols, rows = pattern
    wanted = {0, 1, cols - 1, cols, (rows - 1) * cols, rows * cols - 1}
    return [i for i, k in enumerate(ids) if k in wanted]


def plot_board_view(grey, pixels_px, ids, pattern, size, title: str) -> plt.Figure:
    """One view with its detected points coloured by id and (some) ids written beside them;
    point 0 ringed. ``grey`` None (observations only): the points on a blank frame of ``size``."""
    width, height = size
    fig, ax = plt.subplots(figsize=(8, 8 * height / width + 0.5), layout="constrained")
    if grey is not None:
        _show(ax, grey, (8, 8 * height / width))
    ax.scatter(pixels_px[:, 0], pixels_px[:, 1], c=ids, cmap="turbo", s=12, edgecolors="none")
    for i in _labelled(ids, pattern):
        ax.annotate(
            str(ids[i]),
            pixels_px[i],
            xytext=(3, 3),
            textcoords="offset points",
            fontsize=7,
            color="yellow",
            bbox={"boxstyle": "round,pad=0.1", "fc": "black", "alpha": 0.6, "lw": 0},
        )
    first = list(ids).index(ids.min())
    ax.scatter(*pixels_px[first], s=120, facecolors="none", edgecolors="red", linewidths=1.5)
    ax.set_xlim(-0.5, width - 0.5)
    ax.set_ylim(height - 0.5, -0.5)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("u [px]")
    ax.set_ylabel("v [px]")
    return fig
