"""The calibrate stage's checks of its input: enough poses (thesis §4.1) and plate centres that
fix the camera's rotation (docs/robustness.md, "Degenerate geometry"). Refusals raise
`SessionError`; warnings go to the stage's `Recorder`."""

from __future__ import annotations

import numpy as np

from ..core.errors import SessionError
from ..core.tables import read_csv_checked
from ..problems import Recorder
from ..session.model import Session

MIN_POSES = 4  # thesis §4.1: G_C T is computed "from the 4th pose on" (PnP on the plate centres)


def require_poses(n_usable: int, path, minimum: int = MIN_POSES) -> None:
    """Refuse to calibrate from fewer than ``minimum`` usable poses (``path``: the file to blame)."""
    if n_usable < minimum:
        raise SessionError(path, f"only {n_usable} usable pose(s); calibration needs at least {minimum} (thesis §4.1)")


def require_detected_poses(session: Session, frames_csv) -> None:
    """Before any fitting: poses.csv lists `MIN_POSES` poses, and frames.csv has an ``ok`` frame at as many."""
    require_poses(len(session.poses), session.folder / "poses.csv")
    table = read_csv_checked(frames_csv, ["pose", "status"], "run the detect stage first")
    require_poses(table.loc[table["status"] == "ok", "pose"].nunique(), frames_csv)


# Plate-centre geometry for the PnP of thesis §4.1 (docs/robustness.md, "Degenerate geometry").
# The rotation about the worst axis is fixed by the points' rms distance from their best-fit line;
# with ~3 mm centre noise per pose (Fig. 13: ±1 cm in z per frame, averaged over 10 frames)
# and 17 poses, 5 cm gives ≈0.5° and 1 cm ≈2.5°.
WARN_SPREAD_M, REFUSE_SPREAD_M = 0.05, 0.01
WARN_CONDITION, REFUSE_CONDITION = 10.0, 100.0


def geometry_conditioning(points_in_base_m, path="poses.csv") -> tuple[float, str]:
    """(condition number, warning or "") of the plate centres' geometry; refuses degenerate sets.

    The condition number is sqrt(largest / smallest eigenvalue) of the centred points' inertia
    tensor, i.e. of the rigid fit's rotation information: 1 for a well spread set, infinite for
    points on a line. Raises `SessionError` (naming ``path``) when the points are nearly
    collinear, nearly coincide, or are not finite.
    """
    points = np.asarray(points_in_base_m, dtype=float).reshape(-1, 3)
    if not np.isfinite(points).all():
        raise SessionError(path, "plate centres in the base frame are not all finite")
    centred = points - points.mean(axis=0)
    scatter = np.sort(np.linalg.eigvalsh(centred.T @ centred / max(len(points), 1)))[::-1]
    inertia = np.array([scatter[1] + scatter[2], scatter[0] + scatter[2], scatter[0] + scatter[1]])
    weakest_m = float(np.sqrt(max(inertia.min(), 0.0)))  # rms distance from the best-fit line
    condition = float(np.sqrt(inertia.max() / inertia.min())) if inertia.min() > 0 else float("inf")
    what = f"rms distance from their best-fit line {weakest_m * 1000:.1f} mm, condition number {condition:.3g}"
    if weakest_m < REFUSE_SPREAD_M or condition > REFUSE_CONDITION:
        shape = "nearly coincide" if np.sqrt(scatter[0]) < REFUSE_SPREAD_M else "are nearly collinear"
        raise SessionError(
            path, f"the {len(points)} plate centres {shape} ({what}); move the arm to poses off that line"
        )
    if weakest_m < WARN_SPREAD_M or condition > WARN_CONDITION:
        return (
            condition,
            f"warning: plate centres spread little off a line ({what}); the camera rotation will be uncertain",
        )
    return condition, ""


def check_calibration_geometry(session: Session, centres_in_base_m, frames_csv, found: Recorder) -> None:
    """The calibrate stage's checks of the poses it will use (plate centres in base, metres).

    Too few poses in poses.csv is the session's fault; too few with detected dots, frames.csv's.
    Degenerate geometry raises; weak geometry is recorded as a warning.
    """
    poses_csv = session.folder / "poses.csv"
    require_poses(len(session.poses), poses_csv)
    require_poses(len(centres_in_base_m), frames_csv)
    _, warning = geometry_conditioning(centres_in_base_m, poses_csv)
    if warning:
        found.add(poses_csv, warning)
