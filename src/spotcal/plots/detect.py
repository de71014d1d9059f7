"""Testing-mode figure: the steps of one frame's detection (`spotcal.detect.testing`)."""

from __future__ import annotations

import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ZOOMED = ("candidates tried", "numbered dots")  # close-ups of the plate: dots are a few pixels wide


def plot_explanation(explanation, title: str = "") -> plt.Figure:
    """One panel per step image, the step notes underneath."""
    images = explanation.images
    cols = 3
    rows = max(1, -(-len(images) // cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.4 * rows + 1.2), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, (name, image) in zip(axes.ravel(), images.items()):
        if name in ZOOMED and explanation.zoom is not None:
            x0, y0, x1, y1 = explanation.zoom
            image = image[y0:y1, x0:x1]
            name += " (close-up)"
        ax.imshow(image, cmap="gray" if image.ndim == 2 else None, interpolation="nearest")
        ax.set_title(name, fontsize=9)
    notes = "\n".join(textwrap.fill(n, 150) for n in explanation.notes)
    fig.text(0.01, 0.01, notes, fontsize=7, family="monospace", va="bottom")
    fig.suptitle(title or f"detection steps: {explanation.result.status}", fontsize=11)
    fig.tight_layout(rect=(0, 0.04 + 0.018 * len(explanation.notes), 1, 0.96))
    return fig


def plot_status(frames) -> plt.Figure:
    """Stacked bars: frames of each pose by detection status (frames.csv)."""
    counts = frames.groupby(["pose", "status"]).size().unstack(fill_value=0)
    order = ["ok"] + sorted(c for c in counts.columns if c != "ok")
    counts = counts[order]
    fig, ax = plt.subplots(figsize=(8, 3.2))
    bottom = None
    for status in counts.columns:
        ax.bar(counts.index.astype(str), counts[status], bottom=bottom, label=status)
        bottom = counts[status] if bottom is None else bottom + counts[status]
    ax.set_xlabel("pose")
    ax.set_ylabel("frames")
    ax.legend(fontsize=7, ncols=min(len(order), 5))
    fig.tight_layout()
    return fig
