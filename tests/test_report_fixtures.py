"""A small hand-made results folder in the shapes of docs/outputs.md, for the report tests.

Its text carries HTML on purpose (a caption with a <script>, a reason with <b>), so that the tests
can see that input text is escaped.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

HOSTILE = "<script>window.hostile=1</script>"

# Table 2 of the thesis implies a camera about 1.19 m above the base, 0.77 m in front, looking down.
CAMERA_IN_BASE = np.array([[0, 1, 0, 0.77], [1, 0, 0, 0.0], [0, 0, -1, 1.19], [0, 0, 0, 1.0]])


def _png(path: Path, seed: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2, 1.5), dpi=50)
    ax.plot(np.random.default_rng(seed).normal(size=10))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def _frames() -> pd.DataFrame:
    status = ["ok"] * 6 + ["missing_red", "too_many_regions"]
    rows = {"frame": range(8), "pose": [0, 0, 1, 1, 2, 2, 3, 3], "file": [f"frames/{i:04d}.png" for i in range(8)],
            "status": status}
    for i in range(1, 5):
        rows[f"u{i}"] = [100.0 + 10 * i] * 8
        rows[f"v{i}"] = [200.0 + 5 * i] * 8
    return pd.DataFrame(rows)


def _write_raw(raw: Path, name: str, frames: pd.DataFrame) -> None:
    raw.mkdir(parents=True)
    (raw / "session.yaml").write_text(yaml.safe_dump({"format": "spotcal-session/1", "kind": "calibration"}))
    truth_pose = CAMERA_IN_BASE.copy()
    truth_pose[0, 3] += 0.001  # the estimate below is 1 mm off along x
    (raw / "truth.yaml").write_text(yaml.safe_dump({"camera_in_base": truth_pose.tolist(), "poses": {}}))
    truth = frames[["frame"] + [f"{c}{i}" for i in range(1, 5) for c in "uv"]].copy()
    truth["u1"] += 0.3  # dot 1 detected 0.3 px off
    truth.to_csv(raw / "truth_dots.csv", index=False)


def _write_results(res: Path, name: str, frames: pd.DataFrame) -> None:
    res.mkdir(parents=True)
    frames.to_csv(res / "frames.csv", index=False)
    pd.DataFrame({"pose": [0, 1, 2, 3], "status": ["ok", "ok", "ok", "given_up"], "good_frames": [2, 2, 2, 0],
                  "tried_frames": [2, 2, 2, 2], "reason": ["", "", "", "<b>missing_red</b>"]}).to_csv(
        res / "detection_poses.csv", index=False)
    methods = {"pnp_centres": {"camera_in_base": CAMERA_IN_BASE.tolist(), "rms_reprojection_px": 0.21,
                               "poses_used": [0, 1, 2]}}
    calibration = {"session": name, "camera_in_base": CAMERA_IN_BASE.tolist(), "method": "pnp_centres",
                   "methods": methods, "uncertainty": {"translation_mm": [0.4, 0.5, 0.9], "rotation_deg": [0.02, 0.03, 0.01]},
                   "poses_rejected": [{"pose": 3, "reason": "too few frames"}]}
    (res / "calibration.json").write_text(json.dumps(calibration))
    pd.DataFrame({"step": [1, 2], "poses": [4, 5], "err_curr_m": [0.0092, 0.016], "err_tot_m": [0.0224, 0.0199]}).to_csv(
        res / "incremental.csv", index=False)
    for stage, seed in (("detect", 1), ("calibrate", 2)):
        _png(res / "plots" / f"{stage}.png", seed)
        manifest = [{"file": f"plots/{stage}.png", "title": f"{stage} figure", "caption": f"A caption {HOSTILE}"}]
        (res / f"{stage}_figures.json").write_text(json.dumps(manifest))
    (res / "tables").mkdir()
    pd.DataFrame({"step": [1], "note": [HOSTILE]}).to_csv(res / "tables" / "table1.csv", index=False)
    (res / "problems.csv").write_text("file,row,stage,message\n")


def make_results(root: Path, name: str = "mini") -> tuple[Path, Path]:
    """Write raw/<name>/ (session.yaml, truth) and results/<name>/; return (results_dir, raw_dir)."""
    frames = _frames()
    _write_raw(root / "raw" / name, name, frames)
    _write_results(root / "results" / name, name, frames)
    return root / "results", root / "raw"


@pytest.fixture(scope="session")
def rendered(tmp_path_factory) -> Path:
    """The report notebook executed and rendered on the hand-made session; returns the results dir."""
    from spotcal.report import execute_notebook, render_html, write_index

    results, raw = make_results(tmp_path_factory.mktemp("report"))
    notebook = Path(__file__).resolve().parents[1] / "notebooks" / "report.py"
    executed = results / "mini" / "report.ipynb"
    execute_notebook(notebook, executed, {"session": "mini", "results_dir": str(results), "raw_dir": str(raw)})
    render_html(executed, results / "mini" / "report.html")
    write_index(results / "index.html", ["mini"], results, raw)
    return results
