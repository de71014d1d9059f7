"""What the intrinsics rule calls (workflow/rules/intrinsics.smk): exactly its inputs and outputs."""

from __future__ import annotations

import logging
from pathlib import Path

import cv2
import numpy as np

from ..core.errors import SessionError
from ..core.io import write_json
from ..core.lens_fit import MIN_VIEWS, Fit, Views, estimate, fit_given, views_of
from ..core.tables import read_csv_checked
from ..detect.checks import require_target_found
from ..problems import guard
from ..session.frames import read_image_size
from ..session.load import load_session
from ..session.model import Session
from .outputs import camera_document

log = logging.getLogger("spotcal.intrinsics")

POINT_COLUMNS = ["frame", "pose", "point", "u", "v"]
WARN_RMS_PX = 1.0  # a board fit this poor means wrong board settings or too simple a lens model
WARN_RELATIVE_FOCAL = 0.01  # 1σ of fx or fy above 1 %: too few views, or too little tilt between them


def _size(session: Session, frames_csv: Path, views: Views) -> tuple[int, int]:
    if session.frame_size is not None:
        return session.frame_size
    table = read_csv_checked(frames_csv, ["frame", "file", "status"], "written by the detect stage")
    used = table[table["frame"].isin(views.frames) & (table["file"].fillna("") != "")]
    for name in used["file"]:
        size = read_image_size(session.folder / str(name))
        if size is not None:
            return size
    raise SessionError(session.folder / "session.yaml", "camera: no image to take the size from; give width and height")


def fit_session(session: Session, frames_csv, points_csv) -> tuple[Fit, Views, str]:
    """The camera of a session and its fit: session.yaml's as given, else estimated from its views."""
    points = read_csv_checked(points_csv, POINT_COLUMNS, "written by the detect stage")
    views = views_of(points, session.target.points_m)
    require_target_found(session, frames_csv, MIN_VIEWS)
    if session.target.count == 1:
        return one_point_camera(session), views, "session.yaml"
    if session.camera is not None:
        try:
            return fit_given(views, session.camera), views, "session.yaml"
        except ValueError as exc:  # a view too small for its PnP (`core.pnp`)
            raise SessionError(points_csv, f"the camera of session.yaml does not fit a view: {exc}") from None
    if len(views) < MIN_VIEWS:
        raise SessionError(
            frames_csv,
            f"{len(views)} view(s) with the target found; estimating the intrinsics needs at least "
            f"{MIN_VIEWS} (ten or more, tilted differently, to fix them well)",
        )
    try:
        return estimate(views, _size(session, Path(frames_csv), views), session.distortion), views, "estimated"
    except cv2.error as exc:
        raise SessionError(
            points_csv, f"OpenCV could not estimate the intrinsics from these views ({exc.err})"
        ) from None


def one_point_camera(session: Session) -> Fit:
    """The camera session.yaml states for a one-point target: a single point has no pose of its own
    in a view, so no view can estimate the camera or measure how well it fits (no RMS, per view nan)."""
    if session.camera is None:
        raise SessionError(
            session.folder / "session.yaml",
            "camera: a one-point target cannot estimate the camera (a single point gives no view a pose); "
            "give width, height, fx, fy, cx, cy and dist",
        )
    return Fit(session.camera, float("nan"), np.array([]), [])


def _warnings(fit: Fit, recorder, points_csv) -> None:
    if fit.rms_px > WARN_RMS_PX:
        recorder.add(
            points_csv,
            f"warning: the camera fits the views to {fit.rms_px:.2f} px RMS only; check the "
            "target's size settings, or free more distortion terms (intrinsics: distortion)",
        )
    if fit.sigma is not None:
        worst = max(fit.sigma["fx"] / fit.camera.fx, fit.sigma["fy"] / fit.camera.fy)
        if worst > WARN_RELATIVE_FOCAL:
            recorder.add(
                points_csv,
                f"warning: the focal length is uncertain by {worst:.1%} (1 sigma); "
                "add views with the board tilted more and nearer the image corners",
            )


def estimate_intrinsics(session_yaml, frames, points, camera_json, figures=None, poses=None) -> dict:
    """camera.json of a session, and its figures (listed in ``figures``) unless ``figures`` is None.

    ``frames``, ``points``: the detect stage's frames.csv and points.csv; ``poses``: poses.csv,
    which the loader reads beside ``session_yaml``. Bad input ends in problems.csv.
    """
    folder = Path(session_yaml).parent
    with guard("intrinsics", Path(camera_json).parent / "problems.csv", folder.name) as recorder:
        session = load_session(folder)
        fit, views, source = fit_session(session, frames, points)
        _warnings(fit, recorder, points)
        doc = camera_document(fit, source, views, session.distortion)
        write_json(camera_json, doc)
        log.info("%s: camera %s, %d views, RMS %.4f px", session.name, source, len(views), fit.rms_px)
        if figures is not None:
            # matplotlib only where figures are drawn: keeps the command line (--no-figures) fast
            from .figures import write_figures

            write_figures(fit, views, source, figures)
    return doc
