"""Figures for the report: PNGs under ``results/<session>/plots/`` and the manifest that lists them.

Every stage's ``plots.py`` returns matplotlib figures; its ``figures.py`` hands each to a
`Manifest`, which saves it and records ``{file, title, caption}`` (paths relative to the session's
results folder) for ``<stage>_figures.json``, the list the report notebook shows in order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

# headless: the workflow and the tests run without a display
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .io import atomic_path, write_json  # noqa: E402

DPI = 110


def save_figure(fig: plt.Figure, path) -> None:
    """PNG written atomically, without the matplotlib version in its metadata (byte-stable reruns)."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=DPI, metadata={"Software": None})
    plt.close(fig)


@dataclass
class Manifest:
    """The figures one stage adds to a session's report, in the order the report shows them."""

    folder: Path  # the session's results folder: entries are relative to it
    entries: list[dict] = field(default_factory=list)

    def add(self, fig: plt.Figure, file: str, title: str, caption: str) -> None:
        """Save ``fig`` as ``folder/file`` and list it."""
        save_figure(fig, Path(self.folder) / file)
        self.entries.append({"file": file, "title": title, "caption": caption})

    def write(self, path) -> Path:
        """The manifest ``<stage>_figures.json``."""
        return write_json(path, self.entries)
