"""What the calibrate rule calls (workflow/rules/calibrate.smk): exactly its inputs and outputs.

One calibration for every target and both setups (`point_pipeline.calibrate_points`): the sensor
and the target's mount, every method judged by leave-one-pose-out, the answer's 1σ and warnings;
the answer exported for robot software (`spotcal.export`); where the session has a truth, every
method's true error (calibration.json's ``accuracy``, `accuracy`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.errors import SessionError
from ..core.io import read_json, write_json
from ..core.lens_fit import views_of
from ..core.parallel import cores
from ..core.tables import read_csv_checked
from ..core.transforms import Transform
from ..detect.checks import require_target_found
from ..export.stage import export_answer
from ..intrinsics.outputs import read_camera_json
from ..problems import guard
from ..session.load import load_session
from ..session.targets import SENSOR_NAME
from ..session.truth import load_target_truth, load_truth
from . import one_point, plausibility, point_pipeline
from .checks import check_calibration_geometry, check_motion, require_detected_poses
from .closed_forms import MIN_VIEWS
from .observations import first_effector_per_pose, first_joints_per_pose
from .outputs import write_document, write_point_outputs
from .points import POINT_COLUMNS, point_data, unseen_poses

DEFAULT_BOOTSTRAP = 200
DEFAULT_TRIALS = 200


def calibrate(
    session_yaml,
    frames,
    points,
    calibration,
    ros,
    matrix,
    figures,
    launch,
    command,
    pose_yaml,
    controller,
    readme,
    arm_correction,
    camera=(),
    truth=(),
    poses=None,
    frame_id: str | None = None,
    child_frame_id: str = "camera_optical_frame",
    bootstrap: int = DEFAULT_BOOTSTRAP,
    trials: int = DEFAULT_TRIALS,
    threads: int = 1,
) -> list[Path]:
    """calibration.json, the sensor's ROS YAML and 4x4 text, the export files, and the
    leave-one-pose-out figures listed in ``figures`` (unless None) of a calibration session of any target.

    ``points``, ``frames``: the detect stage's points.csv and frames.csv; ``camera``: the
    intrinsics stage's camera.json (given or estimated; a four-dot session states its camera in
    session.yaml and has none); ``truth``: truth.yaml (and truth_points.csv) where the session has
    them; ``poses``: the session's poses.csv, which the loader reads beside ``session_yaml``;
    ``threads``: the job's cores, which its independent pieces share (`parallel.cores`: the
    leave-one-pose-out refits, the noise model's searches, the figures).
    """
    problems = Path(calibration).parent / "problems.csv"
    with cores(threads), guard("calibrate", problems, Path(session_yaml).parent.name) as recorder:
        session = load_session(Path(session_yaml).parent)
        check_reach(session)
        target, dots = session.target, session.target.type == "four_dots"
        if dots:
            require_detected_poses(session, frames)
        else:
            require_target_found(session, frames, MIN_VIEWS)
        effector = first_effector_per_pose(session)
        table = read_csv_checked(points, POINT_COLUMNS, "run the detect stage first")
        frame = "plate" if dots else "target"
        data = point_data(
            table, effector, target.points_m, session.setup, points, frame, first_joints_per_pose(session)
        )
        if dots:
            centres = (data.chain @ target.mount.matrix)[:, :3, 3]
            check_calibration_geometry(session, centres, frames, recorder)
        motion = check_motion(data.chain, session.setup, target.mount_known, session.folder / "poses.csv")
        if motion:
            recorder.add(session.folder / "poses.csv", motion)
        intrinsics = read_camera_json(camera[0]) if camera else session.camera
        if target.count == 1:
            written = _one_point(session, data, intrinsics, effector, motion, points, (calibration, ros, matrix))
        else:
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
            lens = stated_lens_warnings(session, table, intrinsics, camera[0]) if camera else []
            warnings = _warnings(session, data, intrinsics, result.views, result, result.rms_px[result.method], lens)
            sensors = {name: result.estimates[name].sensor for name in point_pipeline.FITS}
            plausibility.check_camera_distance(sensors, target.type, session.folder, warnings)
            if motion:  # calibration.json's warnings are sentences
                warnings = ["T" + motion.removeprefix("warning: t"), *warnings]
            scale = point_pipeline.scale_warnings(result, target.type)
            for sentence in scale:  # session.yaml's size is what to correct
                recorder.add(session.folder / "session.yaml", f"warning: {sentence[0].lower()}{sentence[1:]}")
            warnings += [*scale, *point_pipeline.coverage_warnings(result), *point_pipeline.plain_warnings(result)]
            written = write_point_outputs(result, calibration, ros, matrix, warnings)
        if truth:
            found = read_json(calibration)
            try:
                found["accuracy"] = accuracy_of(session, found, Path(truth[0]).parent, frames, trials)
            except SessionError as exc:  # a truth that does not fit the session costs the accuracy, not the answer
                recorder.add(exc.path, f"warning: no accuracy against the truth: {exc.message}", exc.row)
            else:
                write_json(calibration, found)
        exported = export_answer(
            calibration, launch, command, pose_yaml, controller, readme, arm_correction, frame_id, child_frame_id
        )
        if figures is None:
            return [*written, *exported]
        # matplotlib only where figures are drawn: keeps the command line (and the other rules) fast
        from .figures import write_point_figures

        drawn = write_point_figures(read_json(calibration), figures, effector, target.points_m, intrinsics)
        return [*written, *exported, drawn]


def _one_point(session, data, intrinsics, effector, motion: str, points, paths) -> list[Path]:
    """calibration.json, the ROS YAML and 4x4 text (``paths``) of a one-point target (`one_point`)."""
    target = session.target
    found = one_point.calibrate_one_point(
        session.name, data, intrinsics, target.mount, target.mount_known, unseen_poses(effector, data), points
    )
    found["warnings"] = ["T" + motion.removeprefix("warning: t")] if motion else []
    return write_document(found, Transform.from_matrix(found[SENSOR_NAME[session.setup]], *data.sensor_frames), *paths)


def accuracy_of(session, calibration: dict, folder: Path, frames_csv, trials: int) -> dict:
    """Every method's true error against the session's truth (``folder``: truth.yaml's): the
    four-dot plate's with its ideal-estimator bounds where the truth has the dots, any other
    target's sensor and mount."""
    # the ideal bound's Monte-Carlo only where there is truth: keeps the command line (and the job) fast
    from .accuracy import accuracy_document, point_accuracy_document

    if session.target.type == "four_dots":
        return accuracy_document(session, load_truth(folder), calibration, frames_csv, trials)
    truth = load_target_truth(folder)
    if truth.setup != session.setup:
        raise SessionError(
            folder / "truth.yaml",
            f"setup: {truth.setup}, but the session is {session.setup}: a truth of the other setup gives "
            f"{truth.rig.name}, not the {SENSOR_NAME[session.setup]} this session finds",
        )
    return point_accuracy_document(calibration, truth)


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


def stated_lens_warnings(session, points_table, intrinsics, camera_json) -> list[str]:
    """`plausibility.lens_warnings` of a camera session.yaml states (an estimated one is the views' own)."""
    if read_json(camera_json).get("source") != "session.yaml":
        return []
    return plausibility.lens_warnings(views_of(points_table, session.target.points_m), intrinsics, session.distortion)
