"""Detected dots against a simulated session's truth_dots.csv (docs/session-format.md).

Only accuracy pages, benchmarks and tests read truth; the detection never does.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .pipeline import DOT_COLUMNS

WRONG_DOT_PX = 3.0  # further than this from its true position a dot is another object, not noise


def read_truth_dots(session_dir) -> pd.DataFrame:
    return pd.read_csv(Path(session_dir) / "truth_dots.csv").set_index("frame")


def dot_errors_px(frames: pd.DataFrame, truth: pd.DataFrame) -> pd.DataFrame:
    """Per accepted frame and visible dot: ``frame, dot, error_px`` (distance to the true centre)."""
    ok = frames[frames["status"] == "ok"].set_index("frame")
    found = ok[DOT_COLUMNS].to_numpy(float).reshape(-1, 4, 2)
    true = truth.loc[ok.index, DOT_COLUMNS].to_numpy(float).reshape(-1, 4, 2)
    error = np.linalg.norm(found - true, axis=2)
    visible = truth.loc[ok.index, [f"visible{i}" for i in range(1, 5)]].to_numpy(bool)
    frame, dot = np.nonzero(visible)
    return pd.DataFrame({"frame": ok.index.to_numpy()[frame], "dot": dot + 1, "error_px": error[frame, dot]})


def summary(errors: pd.DataFrame) -> dict:
    """Median and 95th percentile error (px) and the share of dots further than `WRONG_DOT_PX`."""
    e = errors["error_px"].to_numpy()
    if not len(e):
        return {"dots": 0, "median_px": np.nan, "p95_px": np.nan, "max_px": np.nan, "wrong_dot_rate": np.nan}
    return {
        "dots": len(e),
        "median_px": float(np.median(e)),
        "p95_px": float(np.percentile(e, 95)),
        "max_px": float(e.max()),
        "wrong_dot_rate": float(np.mean(e > WRONG_DOT_PX)),
    }
