"""The detect stage's figures: testing mode on one accepted and one rejected frame, status per pose."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..core.figures import Manifest
from ..session.model import Session
from .pipeline import read_frame
from .plots import plot_explanation, plot_status
from .testing import explain_frame

STEPS_PLOT = "plots/detect_steps.png"
REJECTED_PLOT = "plots/detect_steps_rejected.png"
STATUS_PLOT = "plots/detect_status.png"


def _explain(session: Session, frames: pd.DataFrame, row: int, title: str):
    frame = frames.iloc[row]
    # an unreadable frame may be a FIFO or a decompression bomb: its steps are its reason alone
    image = None if frame["status"] == "unreadable" else read_frame(session.folder / str(frame["file"]))
    explanation = explain_frame(image, session.detection, session.camera, session.plate)
    return plot_explanation(explanation, f"{title}: frame {frame['frame']} ({frame['file']}), pose {frame['pose']}")


def write_figures(session: Session, frames: pd.DataFrame, poses: pd.DataFrame, manifest_path, steps_png=None) -> Path:
    """Testing-mode figures of one accepted and one rejected frame, the status per pose, and
    detect_figures.json (``manifest_path``); the first figure is ``steps_png`` (default beside it)."""
    manifest = Manifest(Path(manifest_path).parent)
    steps = Path(steps_png).relative_to(manifest.folder).as_posix() if steps_png else STEPS_PLOT
    tried = frames["status"] != "not_needed"
    ok = frames.index[frames["status"] == "ok"]
    rejected = frames.index[tried & ~frames["status"].isin(["ok", "pose_given_up"])]
    shown = ok[0] if len(ok) else frames.index[0]
    manifest.add(
        _explain(session, frames, shown, "testing mode"),
        steps,
        "Detection step by step (FraDIA testing mode)",
        "Thresholding with the green and red HSV boxes, 4-connected regions and the size filter, "
        "the candidate dot sets tried (the thesis's size pick first, then near-parallelograms, each checked by "
        "the square fit, sizes and glare) and the "
        "numbered dots (eq. 5-7) with the centre at the diagonals' intersection.",
    )
    if len(rejected):
        status = frames.loc[rejected[0], "status"]
        manifest.add(
            _explain(session, frames, rejected[0], f"first rejected frame ({status})"),
            REJECTED_PLOT,
            f"The first rejected frame: {status}",
            "The same steps for the first frame that was not accepted, with the reason.",
        )
    manifest.add(
        plot_status(frames),
        STATUS_PLOT,
        "Frame status per pose",
        f"Every frame accounted for: {len(frames)} frames, {len(ok)} ok, "
        f"{int((poses['status'] == 'given_up').sum())} of {len(poses)} poses given up (§4.2 rule).",
    )
    return manifest.write(manifest_path)
