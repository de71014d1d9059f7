"""Which of the localise figures a session gets, their tables, PNGs and manifest entries.

* a static session with a ``height`` column: Fig. 17; with a ``tilt`` column: Fig. 18;
* any other static session (a still plate): Fig. 13 and the Fig. 14-16 running mean;
* any session with ground truth: §3.2, IPPE-square and Appendix B against truth by distance.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..core.figures import Manifest
from ..core.tables import write_csv
from ..session.model import Session
from . import experiments, plots
from .accuracy import averaged_pose_errors, frame_errors, pose_errors


def still_figures(session: Session, positions: pd.DataFrame, manifest: Manifest) -> None:
    frames = experiments.still_frames(positions)
    distance_cm = 100 * float(np.median(frames[[f"z{j}" for j in (1, 2, 3, 4)]].to_numpy()))
    scatter = experiments.scatter(frames)
    running = experiments.running_weighted_z(frames)
    out = manifest.folder
    write_csv(out / "tables/localise_scatter.csv", scatter)
    write_csv(out / "tables/localise_running_mean.csv", running)
    where = f"{session.name}, {len(frames)} frames of a still plate at z ≈ {distance_cm:.0f} cm"
    manifest.add(
        plots.plot_scatter(scatter, f"Fig. 13 analogue: {where}"),
        "plots/localise_scatter.png",
        "Spread of §3.2 positions over frames of a still plate (thesis Fig. 13)",
        f"x, y, z of each dot minus its mean over {len(frames)} frames ({where}); the thesis saw z within "
        "about ±1 cm and x, y an order of magnitude less.",
    )
    manifest.add(
        plots.plot_running_mean(running, f"Fig. 14-16 analogue: {where}"),
        "plots/localise_running_mean.png",
        "Running weighted mean of z (thesis Fig. 14-16)",
        f"Eq. 34 mean of z over the first i frames minus the mean over all ({where}); symbols: dots, "
        "line: centre. The thesis found 10-15 frames enough and chose n = 10.",
    )


def height_figures(session: Session, pose_positions: pd.DataFrame, manifest: Manifest) -> None:
    table = experiments.height_response(pose_positions, experiments.per_pose(session.frames, "height"))
    write_csv(manifest.folder / "tables/localise_height.csv", table)
    manifest.add(
        plots.plot_height(table, f"Fig. 17 analogue: {session.name}"),
        "plots/localise_height.png",
        "Measured against true height change (thesis Fig. 17)",
        "Decrease of each dot's z (eq. 34 pose means) against the plate's rise from its first "
        "position (poses.csv column height); the line is perfect agreement. Right: measured minus true.",
    )


def tilt_figures(session: Session, pose_positions: pd.DataFrame, manifest: Manifest) -> None:
    table = experiments.tilt_response(
        pose_positions, experiments.per_pose(session.frames, "tilt"), session.plate.side_m
    )
    write_csv(manifest.folder / "tables/localise_tilt.csv", table)
    manifest.add(
        plots.plot_tilt(table, f"Fig. 18 analogue: {session.name}"),
        "plots/localise_tilt.png",
        "Tilt sensitivity (thesis Fig. 18)",
        "Left: tilt of the plate normal from §3.2 dots against the true tilt (poses.csv column tilt). "
        "Right: change of the height difference of opposite dots; their root-sum-square should "
        "follow a√2·sin(tilt).",
    )


def accuracy_figures(
    session: Session, frames: pd.DataFrame, positions: pd.DataFrame, plate_in_camera_by_pose: dict, manifest: Manifest
) -> None:
    truth = np.array([plate_in_camera_by_pose[p] for p in positions["pose"]]).reshape(-1, 4, 4)
    errors = frame_errors(session, frames, positions, truth)
    summary = pose_errors(errors)
    averaged = averaged_pose_errors(
        positions, plate_in_camera_by_pose, session.plate.dots_in_plate_m, session.capture.max_error
    )
    out = manifest.folder
    write_csv(out / "tables/localise_accuracy_frames.csv", errors)
    write_csv(out / "tables/localise_accuracy.csv", summary)
    write_csv(out / "tables/localise_accuracy_pose_mean.csv", averaged)
    manifest.add(
        plots.plot_accuracy(summary, f"Dot positions against truth: {session.name}"),
        "plots/localise_accuracy.png",
        "Dot positions in the camera frame against truth",
        "Per pose, mean over its frames: error of the dots and of the centre against plate-camera "
        "distance for §3.2 (thesis start; without undistortion as in the thesis; with IPPE starts "
        "too), cv2.solvePnP IPPE_SQUARE and Appendix B built from the §3.2 dots. Tables: "
        "tables/localise_accuracy*.csv (the eq. 34 pose means in localise_accuracy_pose_mean.csv).",
    )


def add_figures(
    session: Session,
    frames: pd.DataFrame,
    positions: pd.DataFrame,
    pose_positions: pd.DataFrame,
    manifest: Manifest,
    plate_in_camera_by_pose: dict | None = None,
) -> None:
    """Every figure that applies to ``session``, added to ``manifest`` (its tables beside it)."""
    if session.kind == "static" and not positions.empty:
        if "height" in session.frames.columns:
            height_figures(session, pose_positions, manifest)
        elif "tilt" in session.frames.columns:
            tilt_figures(session, pose_positions, manifest)
        elif "gx" not in session.frames.columns:  # a dot-search session is no still-plate experiment
            still_figures(session, positions, manifest)
    if plate_in_camera_by_pose is not None and not positions.empty:
        accuracy_figures(session, frames, positions, plate_in_camera_by_pose, manifest)
