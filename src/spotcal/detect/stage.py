"""The detect stage: a session folder -> results/<session>/frames.csv, detection_poses.csv, figures."""

from __future__ import annotations

import logging
from pathlib import Path

import pandas as pd

from spotcal.io import write_csv, write_json
from spotcal.plots import save_figure
from spotcal.problems import check_detected_frames, check_session_input, guard
from spotcal.session import Session, load_session

from .pipeline import detect_session, read_frame
from .testing import explain_frame

log = logging.getLogger("spotcal.detect")
STEPS_PLOT = "plots/detect_steps.png"
REJECTED_PLOT = "plots/detect_steps_rejected.png"
STATUS_PLOT = "plots/detect_status.png"


def run_detect(session_dir, results_dir, figures: bool = True) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Detect a session and write its results; bad input ends in problems.csv (spotcal.problems.guard)."""
    out = Path(results_dir)
    with guard("detect", out / "problems.csv", Path(session_dir).name) as recorder:
        session = load_session(session_dir)
        named = check_session_input(session, recorder)
        frames, poses = detect_session(session)
        write_csv(out / "frames.csv", frames)
        write_csv(out / "detection_poses.csv", poses)
        check_detected_frames(session, frames, recorder, named)
        counts = frames["status"].value_counts().sort_index()
        log.info("%s: %s", session.name, ", ".join(f"{s} {n}" for s, n in counts.items()))
        if figures:
            write_json(out / "detect_figures.json", write_figures(session, frames, poses, out))
    return frames, poses


def _explain(session: Session, frames: pd.DataFrame, row: int, path: Path, title: str) -> None:
    from spotcal.plots.detect import plot_explanation

    frame = frames.iloc[row]
    image = read_frame(session.folder / str(frame["file"]))
    explanation = explain_frame(image, session.detection, session.camera, session.plate)
    fig = plot_explanation(explanation, f"{title}: frame {frame['frame']} ({frame['file']}), pose {frame['pose']}")
    save_figure(fig, path)


def write_figures(session: Session, frames: pd.DataFrame, poses: pd.DataFrame, out: Path) -> list[dict]:
    """Testing-mode figures of one accepted and one rejected frame, and the status per pose."""
    from spotcal.plots.detect import plot_status

    tried = frames["status"] != "not_needed"
    ok = frames.index[frames["status"] == "ok"]
    rejected = frames.index[tried & ~frames["status"].isin(["ok", "pose_given_up"])]
    shown = ok[0] if len(ok) else frames.index[0]
    _explain(session, frames, shown, out / STEPS_PLOT, "testing mode")
    manifest = [{"file": STEPS_PLOT, "title": "Detection step by step (FraDIA testing mode)",
                 "caption": "Thresholding with the green and red HSV boxes, 4-connected regions and the size filter, "
                            "the candidate dot sets tried (the thesis's size pick first, then near-parallelograms, each checked by "
                            "the square fit, sizes and glare) and the "
                            "numbered dots (eq. 5-7) with the centre at the diagonals' intersection."}]
    if len(rejected):
        status = frames.loc[rejected[0], "status"]
        _explain(session, frames, rejected[0], out / REJECTED_PLOT, f"first rejected frame ({status})")
        manifest.append({"file": REJECTED_PLOT, "title": f"The first rejected frame: {status}",
                         "caption": "The same steps for the first frame that was not accepted, with the reason."})
    save_figure(plot_status(frames), out / STATUS_PLOT)
    manifest.append({"file": STATUS_PLOT, "title": "Frame status per pose",
                     "caption": f"Every frame accounted for: {len(frames)} frames, {len(ok)} ok, "
                                f"{int((poses['status'] == 'given_up').sum())} of {len(poses)} poses given up (§4.2 rule)."})
    return manifest
