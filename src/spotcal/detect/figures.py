"""The detect stage's figures: for the four dots, testing mode on one accepted and one rejected frame;
for boards, one view's numbered points; for both, the status per pose."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..core.figures import Manifest
from ..session.model import Session
from .boards import read_grey
from .pipeline import read_frame
from .plots import plot_board_view, plot_explanation, plot_status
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


BOARD_PLOT = "plots/detect_points.png"


def write_board_figures(session: Session, frames: pd.DataFrame, points: pd.DataFrame, manifest_path) -> Path:
    """The first accepted view with its numbered points, the status per pose, and detect_figures.json."""
    manifest = Manifest(Path(manifest_path).parent)
    target, ok = session.target, frames[frames["status"] == "ok"]
    if len(ok):
        first = ok.iloc[0]
        view = points[points["frame"] == first["frame"]]
        grey = read_grey(session.folder / str(first["file"])) if first["file"] else None
        size = session.frame_size or ((grey.shape[1], grey.shape[0]) if grey is not None else _extent(points))
        source = "observations.csv" if session.observations is not None else "detected"
        manifest.add(
            plot_board_view(
                grey,
                view[["u", "v"]].to_numpy(),
                view["point"].to_numpy(),
                target.pattern,
                size,
                f"frame {first['frame']} ({first['file'] or 'no image'}), pose {first['pose']}: "
                f"{len(view)} points, {source}",
            ),
            BOARD_PLOT,
            f"The {target.type.replace('_', ' ')} target's points, numbered",
            "The first accepted frame with its points coloured by number and point 0 ringed; the numbering is "
            "the target's own (docs/session-format.md): the same physical point has the same number in every view "
            "(docs/detection.md, Boards).",
        )
    manifest.add(
        plot_status(frames),
        STATUS_PLOT,
        "Frame status per pose",
        f"Every frame accounted for: {len(frames)} frames, {len(ok)} ok; the others with their reason in frames.csv.",
    )
    return manifest.write(manifest_path)


def _extent(points: pd.DataFrame) -> tuple[int, int]:
    return int(points["u"].max()) + 1, int(points["v"].max()) + 1
