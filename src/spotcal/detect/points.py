"""A board or points session -> frames.csv and points.csv (docs/outputs.md).

Every frame of poses.csv gets a status: ``ok`` (its points are in points.csv) or why not
(``unreadable``, ``wrong_size``, ``not_found``, ``ambiguous_numbering``,
``inconsistent_numbering``; ``no_points`` and ``too_few_points`` for a frame observations.csv has
nothing or fewer than four points for). Points are
numbered as the target (`spotcal.session.targets`), tied to the physical board in every view
(`spotcal.detect.numbering`). A session with observations.csv reads no image: both tables come
from it.
"""

from __future__ import annotations

import logging
from itertools import repeat

import cv2
import numpy as np
import pandas as pd

from ..core.lens_fit import Views, estimate, fit_given
from ..core.tables import dots_as_rows
from ..session.frames import frame_problem
from ..session.model import Session
from ..session.observations import XYZ, read_observations
from ..session.targets import point_symmetries
from .boards import MIN_POINTS, BoardView, find_board, read_grey
from .numbering import MIN_VIEWS, TOLERANCE_DEG, consistent_across_views, fix_view
from .pairing import check_pairing
from .pool import frame_pool

log = logging.getLogger("spotcal.detect")

FRAME_COLUMNS = ["frame", "pose", "file", "status", "points", "message"]
POINT_COLUMNS = ["frame", "pose", "point", "u", "v"]
DECIMALS_PX = 4  # as the four-dot frames.csv: far below any corner noise, stable across platforms
# Without a stated camera, the numbering check's camera comes from at most this many views spread
# over the session, then each view's pose by PnP: calibrateCamera's cost grows with the cube of the
# views (0.4 s for 100, 7 s for 300), and the check needs the rotations only to degrees.
CHECK_CAMERA_VIEWS = 30


def _examine(session: Session, i: int, size: tuple[int, int] | None) -> tuple[BoardView, tuple[int, int] | None]:
    """One frame's detection, and the frame's size (the first readable frame sets it when session.yaml does not)."""
    path = session.frame_path(i)
    problem = frame_problem(path, size, colour=False)
    if problem:
        return BoardView(*problem), size
    grey = read_grey(path)
    if grey is None:
        return BoardView("unreadable", "the image could not be decoded"), size
    size = size or (grey.shape[1], grey.shape[0])
    view = find_board(grey, session.target)
    if view.status == "ok" and session.target.type != "charuco":
        status, message, pixels = fix_view(session.target, grey, view.pixels_px)
        view = BoardView(status, message, view.ids if pixels is not None else None, pixels)
    return view, size


def detect_views(session: Session, threads: int = 1) -> list[BoardView]:
    """Every frame of the session, in poses.csv order, numbered physically (across views too),
    decoded and detected on ``threads`` threads (`frame_pool`): the same views on any number."""
    size, count = session.frame_size, len(session.frames)
    views: list[BoardView] = []
    while size is None and len(views) < count:  # the first readable frame sets the size: those in order
        view, size = _examine(session, len(views), size)
        views.append(view)
    with frame_pool(threads) as pool:
        examined = (pool.map if pool else map)(_examine, repeat(session), range(len(views), count), repeat(size))
        views += [view for view, _ in examined]
    for frame, view in zip(session.frames["frame"], views):
        if view.status != "ok":
            log.debug("frame %s: %s: %s", frame, view.status, view.message)
    _across_views(session, views, size)
    return views


def _view_set(session: Session, views: list[BoardView], rows: list[int]) -> Views:
    frames = session.frames
    return Views(
        frames["frame"].to_numpy()[rows],
        frames["pose"].to_numpy()[rows],
        [session.target.points_m[views[r].ids] for r in rows],
        [views[r].pixels_px for r in rows],
    )


def _unresolved(views: list[BoardView], rows: list[int], why: str) -> None:
    for r in rows:
        if views[r].status == "half_turn_open":
            views[r] = BoardView("ambiguous_numbering", f"the grid's two ends look alike and {why}")


def _across_views(session: Session, views: list[BoardView], size) -> None:
    """Numbering against the robot (`consistent_across_views`), in place: half-turn symmetric grids
    are turned as the robot says, views that disagree with it are refused."""
    rows = [i for i, v in enumerate(views) if v.status in ("ok", "half_turn_open")]
    if len(rows) < MIN_VIEWS or session.effector_in_base is None:
        _unresolved(views, rows, f"{len(rows)} views are too few to tell them apart by the robot (need {MIN_VIEWS})")
        return
    try:
        fit = _poses_fit(session, views, rows, size)
    except (cv2.error, ValueError) as exc:  # ValueError: a view too small for its PnP (`core.pnp`)
        log.warning(
            "%s: no board poses to check the numbering against the robot (%s)", session.name, getattr(exc, "err", exc)
        )
        _unresolved(views, rows, "the views' board poses could not be fitted to compare them with the robot")
        return
    effector = np.array([session.effector_in_base[r].rotation for r in rows])
    board = np.array([pose.rotation for pose in fit.target_in_camera])
    open_turn = any(views[r].status == "half_turn_open" for r in rows)
    turns, mismatch = consistent_across_views(board, effector, open_turn)
    if (mismatch > TOLERANCE_DEG).any():  # the readings paired wrongly, before every view is inconsistent
        check_pairing(session, rows, board, mismatch <= TOLERANCE_DEG, open_turn)
    half_turn = point_symmetries(session.target.points_m).get("half_turn")
    for r, turn, off in zip(rows, turns, mismatch):
        view = views[r]
        if off > TOLERANCE_DEG:
            views[r] = BoardView(
                "inconsistent_numbering",
                f"its turn against the other views differs from the robot's by {off:.1f} deg (median): its "
                "numbering is turned, or its robot reading is wrong",
            )
            continue
        views[r] = BoardView("ok", "", view.ids, view.pixels_px[half_turn] if turn else view.pixels_px)


def _poses_fit(session: Session, views: list[BoardView], rows: list[int], size):
    """Each view's board pose, with the given camera or one estimated from these views (from
    `CHECK_CAMERA_VIEWS` of them in a larger session; a half-turn symmetric grid numbered either
    way is the same point set, so the intrinsics do not care)."""
    chosen = _view_set(session, views, rows)
    if session.camera is not None:
        return fit_given(chosen, session.camera)
    if len(rows) <= CHECK_CAMERA_VIEWS:
        return estimate(chosen, size, session.distortion)
    spread = [rows[k] for k in np.linspace(0, len(rows) - 1, CHECK_CAMERA_VIEWS).round().astype(int)]
    return fit_given(chosen, estimate(_view_set(session, views, spread), size, session.distortion).camera)


def tables(session: Session, views: list[BoardView]) -> tuple[pd.DataFrame, pd.DataFrame]:
    frames = session.frames[["frame", "pose", "file"]].reset_index(drop=True).copy()
    frames["status"] = [v.status for v in views]
    frames["points"] = [v.count if v.status == "ok" else 0 for v in views]
    frames["message"] = [v.message for v in views]
    parts = [
        pd.DataFrame({"frame": f, "pose": p, "point": v.ids, "u": v.pixels_px[:, 0], "v": v.pixels_px[:, 1]})
        for f, p, v in zip(frames["frame"], frames["pose"], views)
        if v.status == "ok"
    ]
    points = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=POINT_COLUMNS)
    return _sorted(frames[FRAME_COLUMNS], ["frame"]), _sorted(_rounded(points), ["frame", "point"])


def _rounded(points: pd.DataFrame) -> pd.DataFrame:
    points = points.astype({"frame": int, "pose": int, "point": int})
    points[["u", "v"]] = points[["u", "v"]].astype(float).round(DECIMALS_PX)
    return points


def _sorted(table: pd.DataFrame, keys) -> pd.DataFrame:
    return table.sort_values(keys, kind="stable").reset_index(drop=True)


def from_observations(session: Session) -> tuple[pd.DataFrame, pd.DataFrame]:
    """frames.csv and points.csv of a session whose points observations.csv already gives."""
    points = read_observations(session.observations, session.frames, session.target.count, session.frame_size)
    counts = points.groupby("frame").size()
    frames = session.frames[["frame", "pose", "file"]].reset_index(drop=True).copy()
    frames["points"] = frames["frame"].map(counts).fillna(0).astype(int)
    # no pose of its own (OpenCV's PnP asserts), unless the target is one point (`calibrate.one_point`)
    few = (frames["points"] > 0) & (frames["points"] < min(MIN_POINTS, session.target.count))
    frames["status"] = np.select([frames["points"] == 0, few], ["no_points", "too_few_points"], "ok")
    frames["message"] = np.select(
        [frames["points"] == 0, few],
        ["observations.csv has no point of this frame", f"fewer than {MIN_POINTS} points: too few for its pose"],
        "",
    )
    points = points[points["frame"].isin(frames.loc[frames["status"] == "ok", "frame"])]
    columns = POINT_COLUMNS + [c for c in XYZ if c in points.columns]
    return _sorted(frames[FRAME_COLUMNS], ["frame"]), _rounded(points[columns])


def detect_points_of(session: Session, threads: int = 1) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(frames, points) of a session that is not the four-dot plate's, its frames on ``threads`` threads."""
    if session.observations is not None:
        return from_observations(session)
    return tables(session, detect_views(session, threads))


def dots_as_points(frames: pd.DataFrame) -> pd.DataFrame:
    """points.csv of a four-dot session: the ok frames' dots 1..4 as points 0..3, with each dot's
    region area ``area_px`` (frames.csv ``size1..size4``, px²), from which the calibration recovers
    the dots' radius for the centroid-to-centre move (`spotcal.calibrate.refine.centred_on_discs`)."""
    ok = frames[frames["status"] == "ok"]
    columns = [*POINT_COLUMNS, "area_px"]
    points = dots_as_rows(ok, ["frame", "pose"], {"u": "u{k}", "v": "v{k}", "area_px": "size{k}"})
    return _sorted(_rounded(points[columns]), ["frame", "point"])
