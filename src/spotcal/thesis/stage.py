"""What the thesis rule calls: `thesis_analysis`, the thesis's own analysis of a four-dot session in
one job, beside the calibration engine's answer (calibration.json), never feeding it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..calibrate.accuracy import accuracy_table, true_errors
from ..calibrate.observations import CALIBRATE_FIRST, first_effector_per_pose, pose_data, read_pose_positions
from ..calibrate.validation import reprojection_rms_px
from ..core.errors import SessionError
from ..core.figures import Manifest
from ..core.io import read_json, write_json
from ..core.tables import write_csv
from ..core.transforms import Transform
from ..localise.figures import add_figures as add_localise_figures
from ..localise.tables import localise_session, pose_table, read_ok_frames
from ..problems import guard
from ..session.load import load_session
from ..session.model import Session
from ..session.truth import load_truth
from .figures import add_calibration_figures, add_dot_search
from .methods import centred_start, centres_in_base, thesis_methods
from .methods import incremental as method3_steps
from .metrics import dot_search_table, incremental_table, mean_error_m

METHOD3 = "method3_centres_pnp"
METHODS_COLUMNS = ["method", "source", "poses", "rms_reprojection_px", "mean_error_m"]


def thesis_analysis(
    session_yaml,
    frames,
    positions,
    pose_positions,
    figures,
    incremental=None,
    thesis=None,
    calibration=None,
    named_calibration=None,
    truth=(),
    poses=None,
    undistort: bool = True,
    starts: str = "thesis",
) -> list[Path]:
    """The thesis's analysis of a four-dot session (docs/thesis.md), every figure listed in ``figures``
    (thesis_figures.json); returns the files written.

    * every session: positions.csv and pose_positions.csv (§3.2, eq. 20–34, from frames.csv), Fig. 13–18
      where the session is such an experiment, and the positions against truth where ``truth``
      (truth.yaml first, then truth_dots.csv where there is one) is given;
    * a calibration session (``calibration``: the engine's calibration.json): methods 1–3 on the poses
      the engine's recommended method kept, the incremental PnP (``incremental``: incremental.csv),
      ``thesis`` (thesis.json), Table 1 and Fig. 22–25, and methods 1–3's true errors where there is truth;
    * a static session whose session.yaml names a calibration (``named_calibration``: that session's
      calibration.json; none when the name is no calibration session of the run): Table 2.

    ``poses``: the session's poses.csv, which the loader reads beside ``session_yaml``; ``undistort``,
    ``starts``: as `spotcal.localise.thesis.localise`. Inputs a rule gives as an empty list are absent.
    """
    folder = Path(session_yaml).parent
    with guard("thesis", Path(figures).parent / "problems.csv", folder.name):
        session = load_session(folder)
        named = _named_calibration(session, session_yaml, _one(named_calibration))
        ok = read_ok_frames(frames)
        located = localise_session(session, ok, undistort=undistort, starts=starts)
        written = [
            write_csv(positions, located),
            write_csv(pose_positions, pose_table(located, session.capture.max_error)),
        ]
        # the tables as written (10 significant digits), as the figures and methods read them
        located, averaged = pd.read_csv(positions), pd.read_csv(pose_positions)
        known = load_truth(Path(truth[0]).parent) if truth else None
        manifest = Manifest(Path(figures).parent)
        add_localise_figures(session, ok, located, averaged, manifest, true_plates_in_camera(known) if known else None)
        if session.kind == "calibration":
            if not (_one(calibration) and incremental and thesis):
                raise ValueError("a calibration session's thesis analysis needs calibration, incremental and thesis")
            written += calibration_analysis(
                session, frames, pose_positions, _one(calibration), incremental, thesis, manifest, known
            )
        elif named is not None:
            add_dot_search(manifest, dot_search(session, named, averaged), named["session"])
        return [*written, manifest.write(figures)]


def true_plates_in_camera(truth) -> dict | None:
    """pose -> the true plate_in_camera (4x4) of a `session.truth.Truth`; None where it has no poses
    (a measured truth.yaml may have none: then there is nothing to compare)."""
    return {p: t.plate_in_camera.matrix for p, t in truth.poses.items()} or None


def _one(inputs) -> Path | None:
    """A rule's optional single input: a path, or nothing (None or an empty list)."""
    if inputs is None or isinstance(inputs, (str, Path)):
        return None if inputs is None else Path(inputs)
    return Path(inputs[0]) if len(inputs) else None


def _named_calibration(session: Session, session_yaml, calibration: Path | None) -> dict | None:
    """The calibration.json a static session's ``calibration:`` names (None where it names none),
    checked to be that session's."""
    if session.kind != "static" or not session.calibration:
        return None
    if calibration is None:
        raise SessionError(
            session_yaml,
            f"calibration: {session.calibration!r} is not a calibration session of this run: it must name "
            f"a folder beside this one ({session.folder.parent}) whose session.yaml has kind: calibration",
        )
    found = read_json(calibration, CALIBRATE_FIRST)
    if found.get("session") != session.calibration:
        raise SessionError(
            calibration,
            f"is the calibration of {found.get('session')!r}, but session.yaml names {session.calibration!r}",
        )
    return found


def measured_points(session: Session) -> pd.DataFrame:
    """gx, gy, gz of each pose of a static session (first row of the pose), indexed by pose."""
    path = session.folder / "poses.csv"
    missing = [c for c in ("gx", "gy", "gz") if c not in session.frames.columns]
    if missing:
        raise SessionError(path, f"the dot-search validation needs columns gx, gy, gz (missing {', '.join(missing)})")
    first = session.frames.groupby("pose", sort=True).head(1).set_index("pose")
    return first[["gx", "gy", "gz"]].apply(pd.to_numeric, errors="coerce")


def dot_search(session: Session, calibration: dict, pose_positions: pd.DataFrame) -> pd.DataFrame:
    """Table 2: the static session's localised points mapped to base with the named ``calibration``'s
    camera_in_base, against the measured gx, gy, gz."""
    measured = measured_points(session)
    located = pose_positions.set_index("pose")
    used = sorted(set(measured.index) & set(located.index))
    camera_in_base = Transform.from_matrix(calibration["camera_in_base"], "camera", "base")
    return dot_search_table(
        camera_in_base, used, located.loc[used, ["X", "Y", "Z"]].to_numpy(float), measured.loc[used].to_numpy(float)
    )


def kept_poses(calibration: dict, calibration_json, detected) -> np.ndarray:
    """Indices into ``detected`` (pose ids) of the poses the engine's recommended method used."""
    used = sorted(int(p) for p in calibration["methods"][calibration["method"]]["poses_used"])
    unknown = sorted(set(used) - {int(p) for p in detected})
    if unknown:
        raise SessionError(
            calibration_json, f"uses pose {unknown[0]}, which has no detected frame in frames.csv (rerun calibrate)"
        )
    return np.searchsorted(detected, used)


def calibration_analysis(
    session: Session, frames, pose_positions, calibration_json, incremental_csv, thesis_json, manifest, truth=None
) -> list[Path]:
    """Methods 1–3 and the incremental PnP as the thesis computed them, on the dots moved to the images
    of their centres (`methods.centred_start`, on every detected pose) of the poses the engine kept;
    incremental.csv, thesis.json, Table 1 and Fig. 22–25 (and the true errors where ``truth`` has a
    camera_in_base)."""
    found = read_json(calibration_json, CALIBRATE_FIRST)
    data, _, _ = pose_data(session, frames, pose_positions)
    _, centred, radius_m = centred_start(session, data)
    used = centred.subset(kept_poses(found, calibration_json, centred.poses))
    camera, plate = session.camera, session.plate
    estimates = thesis_methods(used, session, estimate_plate=not plate.in_effector_known)
    points = used.points(plate.dots_in_plate_m)
    steps = method3_steps(used, camera, plate.in_effector)
    table = incremental_table(
        [s.sensor for s in steps], used.centre_in_camera_m, centres_in_base(used, plate.in_effector)
    )
    recommended = Transform.from_matrix(found["camera_in_base"], "camera", "base")
    engine_plate = Transform.from_matrix(found["plate_in_effector"], "plate", "effector")
    entries = {
        e.name: {
            "camera_in_base": e.sensor.matrix,
            "plate_in_effector": e.mount.matrix,
            "rms_reprojection_px": reprojection_rms_px(e, points, camera),
            "poses_used": e.poses_used,
            "mean_error_m": mean_error_m(e.sensor, used.centre_in_camera_m, centres_in_base(used, e.mount)),
        }
        for e in sorted(estimates, key=lambda e: e.name)
    }
    best = found["methods"][found["method"]]
    document = {
        "session": session.name,
        "poses_used": used.poses.tolist(),
        "dot_radius_m": radius_m,
        "methods": entries,
        "recommended": {
            "method": found["method"],
            "camera_in_base": recommended.matrix,
            "plate_in_effector": engine_plate.matrix,
            "rms_reprojection_px": best.get("rms_reprojection_px"),
            "poses_used": best["poses_used"],
            "mean_error_m": mean_error_m(recommended, used.centre_in_camera_m, centres_in_base(used, engine_plate)),
        },
        "incremental": {"steps": len(table), **table[["err_curr_m", "err_tot_m"]].iloc[-1].to_dict()},
    }
    if truth is not None and truth.camera_in_base is not None:
        document["accuracy"] = {
            name: true_errors(Transform.from_matrix(e["camera_in_base"], "camera", "base"), truth)
            for name, e in entries.items()
        }
        write_csv(
            manifest.folder / "tables" / "thesis_accuracy.csv",
            accuracy_table({"methods": document["accuracy"]}),
        )
    methods_table = pd.DataFrame(
        [
            [name, "thesis.json", len(e["poses_used"]), e["rms_reprojection_px"], e["mean_error_m"]]
            for name, e in entries.items()
        ]
        + [
            [
                found["method"],
                "calibration.json",
                len(best["poses_used"]),
                best.get("rms_reprojection_px"),
                document["recommended"]["mean_error_m"],
            ]
        ],
        columns=METHODS_COLUMNS,
    )
    in_base = np.stack([(first_effector_per_pose(session)[p] @ engine_plate.matrix)[:3, 3] for p in used.poses])
    in_camera = read_pose_positions(pose_positions).reindex(used.poses)[["X", "Y", "Z"]].to_numpy(float)
    method3 = next(e.sensor for e in estimates if e.name == METHOD3)
    add_calibration_figures(manifest, table, methods_table, recommended, method3, used.poses, in_camera, in_base)
    return [write_csv(incremental_csv, table), write_json(thesis_json, document)]
