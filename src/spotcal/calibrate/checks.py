"""The calibrate stage's checks of its input: enough poses (thesis §4.1) and plate centres that
fix the camera's rotation (docs/robustness.md, "Degenerate geometry"), arm motions that fix the
sensor of the hand-eye fit (`check_motion`: rotations about two axes). Refusals raise
`SessionError`; warnings go to the stage's `Recorder`."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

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


# The arm's motions for the hand-eye fit (docs/robustness.md, "Degenerate motions"): with the mount
# estimated, the sensor is fixed only by rotations between poses about two or more non-parallel
# axes (Tsai and Lenz 1989); pure translations leave its rotation free, rotations about one axis
# its position along that axis. The rotations between every two poses' readings (the rotation
# vectors of chain_i · chain_j⁻¹, as `plausibility.hand_eye_misfit`), their scatter's eigenvalues
# λ1 ≥ λ2 ≥ λ3: √(λ2 + λ3) is the rms rotation off their main axis, the lever that fixes the weakest
# direction. Synthetic rigs (`synthetic.restricted_rig`, 12 poses, 0.1 px, 0.2 mm and 0.02° arm
# error) gave camera positions off by 14 mm at 0.5°, 2–5 mm at 1.5°, 1–3 mm at 3°; one axis or
# translations (0.03–0.06°) 130–1100 mm, with a 1σ no warning flagged. The good sessions have
# 10.7° (the lab, four dots), 11.0° (jin2023), 18.6° (kuka2), 27.5° (the demo's charuco) and
# 27.6° (chessboard_in_hand).
REFUSE_ROTATION_DEG, WARN_ROTATION_DEG = 1.0, 5.0
MIN_MOTION_POSES = 3  # two motions (`closed_forms.MIN_VIEWS`)
MOTION_FRAME = {"eye_to_hand": "base", "eye_in_hand": "effector"}  # the frame chain_i · chain_j⁻¹ turns in
ADD_MOTION = "add poses with the {} turned by 20-40° about two different axes (tilted, not only spun)"
MOVED = {"eye_to_hand": "target (the effector)", "eye_in_hand": "camera (the effector)"}


def motion_spread(chain) -> tuple[float, float, np.ndarray]:
    """(largest rotation between two poses, rms rotation off the main axis, both in degrees; the
    main axis) of the (N, 4, 4) chains' relative rotations chain_i · chain_j⁻¹ (the block above)."""
    t = np.asarray(chain, float)
    i, j = np.triu_indices(len(t), 1)
    if len(i) == 0:
        return 0.0, 0.0, np.array([0.0, 0.0, 1.0])
    relative = np.einsum("pab,pcb->pac", t[i, :3, :3], t[j, :3, :3])
    vectors = Rotation.from_matrix(relative).as_rotvec()
    values, axes = np.linalg.eigh(vectors.T @ vectors / len(vectors))
    off_axis = np.sqrt(max(values[0] + values[1], 0.0))
    return float(np.degrees(np.linalg.norm(vectors, axis=1).max())), float(np.degrees(off_axis)), axes[:, 2]


def check_motion(chain, setup: str, mount_known: bool, path) -> str:
    """Refuse (`SessionError` naming ``path``, the poses.csv) arm poses that differ by translations
    only or, with the mount estimated, by rotations about one axis; return a warning (or "") when
    the rotations off their main axis are few (`WARN_ROTATION_DEG`). A known mount fixes a
    one-axis set (each pose then gives the whole sensor pose), but the fit's closed-form starts
    still need rotations."""
    if len(chain) < MIN_MOTION_POSES:  # too few for any fit: the fit's own check says so
        return ""
    largest, off_axis, axis = motion_spread(chain)
    add, frame = ADD_MOTION.format(MOVED[setup]), MOTION_FRAME[setup]
    where = f"({', '.join(f'{a:+.2f}' for a in axis)}) of the {frame} frame"
    if largest < REFUSE_ROTATION_DEG:
        raise SessionError(
            path,
            f"the arm poses differ by translations only (the largest rotation between two poses is {largest:.2g}°): "
            f"they cannot tell the camera's rotation and position from the target's (hand-eye calibration needs "
            f"rotations about two or more non-parallel axes); {add}",
        )
    if mount_known:
        return ""
    what = f"the rotations between poses spread {off_axis:.2g}° rms off the axis {where}, up to {largest:.3g}° about it"
    if off_axis < REFUSE_ROTATION_DEG:
        raise SessionError(
            path,
            f"the arm turns about one axis only ({what}): the camera's position along that axis is not fixed "
            f"(hand-eye calibration needs rotations about two or more non-parallel axes); {add}",
        )
    if off_axis < WARN_ROTATION_DEG:
        return (
            f"warning: the arm turns little about a second axis ({what}); the camera position will be uncertain: {add}"
        )
    return ""
