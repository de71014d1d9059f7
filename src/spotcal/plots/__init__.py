"""Figures for the report: one module per stage, each writing PNGs under results/<session>/plots/."""

from __future__ import annotations

import matplotlib

# headless: the workflow and the tests run without a display
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..io import atomic_path  # noqa: E402

DPI = 110


def save_figure(fig: plt.Figure, path) -> None:
    """PNG written atomically, without the matplotlib version in its metadata (byte-stable reruns)."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=DPI, metadata={"Software": None})
    plt.close(fig)
