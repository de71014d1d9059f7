"""What the calibrate rules that fit call (workflow/rules/calibrate.smk): exactly their inputs and
outputs. The rules that only draw from their results are `spotcal.calibrate.figures_stage`'s."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from ..core.errors import SessionError
from ..core.io import read_json, write_json
from ..core.lens_fit import views_of
from ..core.tables import read_csv_checked
from ..intrinsics.outputs import read_camera_json
from ..problems import check_calibration_geometry, guard, require_detected_poses
from ..session.load import load_session
from ..session.truth import load_target_truth, load_truth
from . import plausibility, point_pipeline
from .accuracy import accuracy_document, point_accuracy_document
from .closed_forms import view_poses
from .methods import centres_in_base
from .observations import CALIBRATE_FIRST, first_effector_per_pose, pose_data
from .outputs import write_outputs, write_point_outputs
from .pipeline import RECOMMENDED, calibrate
from .points import POINT_COLUMNS, point_data, unseen_poses

DEFAULT_BOOTSTRAP = 200
DEFAULT_TRIALS = 200


def _problems(output) -> Path:
    """The session's problems.csv, beside the stage's ``output``."""
    return Path(output).parent / "problems.csv"


def calibrate_camera(
    session_yaml,
    frames,
    pose_positions,
    calibration,
    incremental,
    ros,
    matrix,
    poses=None,
    bootstrap: int = DEFAULT_BOOTSTRAP,
) -> list[Path]:
    """calibration.json, incremental.csv, camera_in_base.ros.yaml and camera_in_base.txt.

    ``poses``: the session's poses.csv, which the loader reads beside ``session_yaml``.
    """
    with guard("calibrate", _problems(calibration), Path(session_yaml).parent.name) as recorder:
        session = load_session(Path(session_yaml).parent)
        require_detected_poses(session, frames)
        check_reach(session)
        data, dropped, pixel_px = pose_data(session, frames, pose_positions)
        check_calibration_geometry(session, centres_in_base(data, session.plate.in_effector), frames, recorder)
        result = calibrate(session, data, dropped, pixel_px, frames, bootstrap)
        points = replace(data.points(session.plate.dots_in_plate_m), pixel_px=pixel_px)
        views = view_poses(points, session.camera)
        warnings = _warnings(session, points, session.camera, views, result, result.rms_px[RECOMMENDED])
        return write_outputs(result, calibration, incremental, ros, matrix, warnings)


def _warnings(session, data, camera, views, result, rms_px: float, lens=()) -> list[str]:
    """`plausibility.warnings` of a calibration ``result`` of ``data`` (every detected pose, whose
    target_in_camera are ``views``) by the recommended fit of ``rms_px``."""
    used = np.searchsorted(data.poses, result.data.poses)
    alternatives = plausibility.reading_alternatives(session, data.poses)
    return plausibility.warnings(
        data, camera, views, result.fit, result.noise, rms_px, result.validation, alternatives, used, lens
    )


def check_reach(session) -> None:
    """`plausibility.check_reach` of every row of the session's poses.csv; a session without arm
    poses is left to the stage's own check, which says what is missing."""
    if session.effector_in_base is None:
        return
    plausibility.check_reach(np.stack([e.matrix for e in session.effector_in_base]), session.folder / "poses.csv")


def calibrate_accuracy(
    session_yaml, frames, calibration, truth, accuracy, truth_dots=(), poses=None, trials: int = DEFAULT_TRIALS
) -> Path:
    """accuracy.json of a session with truth: true errors against truth.yaml's camera_in_base, and
    the ideal bounds where the truth has the dots (``truth_dots``: truth_dots.csv, where there is one)."""
    with guard("calibrate", _problems(accuracy), Path(session_yaml).parent.name):
        session = load_session(Path(session_yaml).parent)
        found = read_json(calibration, CALIBRATE_FIRST)
        known = load_truth(Path(truth).parent)
        if known.camera_in_base is None:
            raise SessionError(truth, "no camera_in_base: nothing to measure the calibration against")
        return write_json(accuracy, accuracy_document(session, known, found, frames, trials))


def calibrate_points(
    session_yaml, points, camera, calibration, ros, matrix, figures, poses=None, bootstrap: int = DEFAULT_BOOTSTRAP
) -> list[Path]:
    """A session of any target and either setup (docs/calibration.md, "Any target"): calibration.json
    with the sensor and the target's mount, the sensor's ROS YAML and 4x4 text, and the
    leave-one-pose-out figure (``figures``). ``points``: the detect stage's points.csv; ``camera``:
    the intrinsics stage's camera.json (given or estimated)."""
    # matplotlib only where figures are drawn: keeps the command line (and the other rules) fast
    from .figures import write_point_figures

    with guard("calibrate", _problems(calibration), Path(session_yaml).parent.name):
        session = load_session(Path(session_yaml).parent)
        check_reach(session)
        target = session.target
        effector = first_effector_per_pose(session)
        table = read_csv_checked(points, POINT_COLUMNS, "run the detect stage first")
        data = point_data(
            table, effector, target.points_m, session.setup, points, "plate" if target.type == "four_dots" else "target"
        )
        intrinsics = read_camera_json(camera)
        result = point_pipeline.calibrate_points(
            session.name,
            data,
            intrinsics,
            mount=target.mount if target.mount_stated else None,
            mount_known=target.mount_known,
            dropped=unseen_poses(effector, data),
            bootstrap_samples=bootstrap,
            path=points,
        )
        lens = stated_lens_warnings(session, table, intrinsics, camera)
        warnings = _warnings(session, data, intrinsics, result.views, result, result.rms_px[result.method], lens)
        written = write_point_outputs(result, calibration, ros, matrix, warnings)
        return [*written, write_point_figures(read_json(calibration), figures)]


def stated_lens_warnings(session, points_table, intrinsics, camera_json) -> list[str]:
    """`plausibility.lens_warnings` of a camera session.yaml states (an estimated one is the views' own)."""
    if read_json(camera_json).get("source") != "session.yaml":
        return []
    return plausibility.lens_warnings(views_of(points_table, session.target.points_m), intrinsics, session.distortion)


def calibrate_points_accuracy(session_yaml, calibration, truth, accuracy, truth_points=None, poses=None) -> Path:
    """accuracy.json of a session of any target with truth: the true error of every method's sensor
    and mount, and the recommended one's in its 1σ."""
    with guard("calibrate", _problems(accuracy), Path(session_yaml).parent.name):
        found = read_json(calibration, CALIBRATE_FIRST)
        return write_json(accuracy, point_accuracy_document(found, load_target_truth(Path(truth).parent)))
