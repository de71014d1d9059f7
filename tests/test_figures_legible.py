"""Every figure the pipeline makes is legible (issue 16 item 4): no two pieces of text overlap (titles,
axis and tick labels, legends, annotations), no text reaches into another axes' plot or out of the
figure, every axis that carries data is labelled with its unit, and no legend names a code identifier.

Each ``plot_*`` of every stage's ``plots.py`` is drawn here from inputs of the size and shape the
stages give it (17 poses, 10 frames each, the real method names and titles); a ``plot_*`` without a
case here fails `test_every_plot_function_is_drawn_here`.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
from contextlib import contextmanager
from unittest import mock

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from matplotlib.text import Text

import spotcal
from fixtures.drawing import CAMERA, FACING, PLATE, RED, draw, project
from spotcal.core.transforms import Transform
from spotcal.plan.planner import Target
from spotcal.plan.stage import SHIPPED_STUDY
from spotcal.plan.study import summarise
from spotcal.session.model import Detection

RNG = np.random.default_rng(16)
POSES, FRAMES = 17, 10
TOLERANCE_PX = 1.0  # boxes that share at most a pixel's width touch; more is an overlap
UNIT = re.compile(r"\[[^\]]+\]$")  # "plate raised by [mm]"
COUNT = re.compile(r"^(held-out )?(frames?|poses?|step|point|method)\b")  # counts and indices need no unit
IDENTIFIER = re.compile(r"\b[a-z0-9]+(?:_[a-z0-9]+){2,}\b")  # snake_case with two or more underscores


# -- inputs in the shapes the stages give -------------------------------------------------------


def camera_in_base() -> Transform:
    matrix = np.array([[0, 1, 0, 0.77], [1, 0, 0, 0.0], [0, 0, -1, 1.19], [0, 0, 0, 1.0]])
    return Transform.from_matrix(matrix, "camera", "base")


def incremental() -> pd.DataFrame:
    steps = np.arange(1, POSES - 2)
    shrink = 1 / steps[:, None]
    table = pd.DataFrame({"step": steps, "poses": steps + 3})
    for columns, scale, centre in (
        (["tx_m", "ty_m", "tz_m"], 2e-3, (0.77, 0.0, 1.19)),
        (["phi_deg", "theta_deg", "psi_deg"], 0.3, (90.0, 179.5, 0.0)),
        (["roll_deg", "pitch_deg", "yaw_deg"], 0.3, (180.0, 0.0, 90.0)),
    ):
        table[columns] = np.asarray(centre) + scale * shrink * RNG.normal(size=(len(steps), 3))
    table["err_curr_m"] = 1e-3 * (1 + 0.2 * RNG.random(len(steps)))
    table["err_tot_m"] = 1e-3 * (1 + 2 * shrink[:, 0])
    return table


def by_position() -> pd.DataFrame:
    centres = np.column_stack(
        [RNG.uniform(-0.2, 0.2, POSES), RNG.uniform(-0.15, 0.15, POSES), RNG.uniform(0.8, 1.2, POSES)]
    )
    return pd.DataFrame(
        {
            "pose": range(POSES),
            "cx_m": centres[:, 0],
            "cy_m": centres[:, 1],
            "cz_m": centres[:, 2],
            "dp_m": 1e-3 * RNG.gamma(2, 0.5, POSES),
        }
    )


def dot_search() -> pd.DataFrame:
    delta = 1e-3 * RNG.normal(size=(5, 3))
    table = pd.DataFrame(delta, columns=["dx_m", "dy_m", "dz_m"])
    table.insert(0, "pose", range(5))
    table["dp_m"] = np.linalg.norm(delta, axis=1)
    return table


def validation() -> tuple[pd.DataFrame, dict]:
    px = RNG.gamma(2, 0.3, POSES)
    per_pose = pd.DataFrame(
        {
            "pose": range(POSES),
            "points": 4,
            "px_median": px,
            "px_max": 2 * px,
            "mm_median": px * 1.4,
            "mm_max": px * 2.8,
        }
    )
    headline = {f"loo_{unit}_{key}": value for unit in ("px", "mm") for key, value in (("median", 0.6), ("p95", 1.9))}
    return per_pose, headline


def methods(spread: float = 3.0) -> tuple[dict, str]:
    """The methods of a board session (`calibrate.point_pipeline`), with held-out errors within
    ``spread`` of each other (a simulated chessboard's: 0.82-0.88 px median, 1.4-1.6 px p95)."""
    names = [
        "hand_eye_tsai",
        "hand_eye_park",
        "hand_eye_horaud",
        "hand_eye_andreff",
        "hand_eye_daniilidis",
        "robot_world_shah",
        "robot_world_li",
        "hand_eye_tsai, stated mount",
        "reprojection_ls",
        "points_3d_ls",
        "maximum_likelihood",
    ]
    medians = 0.8 * spread ** RNG.random(len(names))
    found = {n: {"validation": {"loo_px_median": m, "loo_px_p95": 1.8 * m}} for n, m in zip(names, medians)}
    return found, "maximum_likelihood"


def frames_table() -> pd.DataFrame:
    status = RNG.choice(["ok"] * 8 + ["missing_red", "too_many_regions", "not_needed"], POSES * FRAMES)
    return pd.DataFrame({"frame": range(POSES * FRAMES), "pose": np.repeat(range(POSES), FRAMES), "status": status})


def explanation():
    from spotcal.detect.testing import explain_frame

    image = np.maximum(draw(project(FACING, (0.0, 0.05, 1.0))), draw([(150.0, 400.0)], colours=(RED,)))
    return explain_frame(image, Detection(), CAMERA, PLATE)


def board_view():
    cols, rows = 9, 6
    u, v = np.meshgrid(100 + 40 * np.arange(cols), 80 + 40 * np.arange(rows))
    pixels = np.column_stack([u.ravel(), v.ravel()]).astype(float)
    grey = np.full((576, 768), 90, np.uint8)
    title = "frame 0 (frames/0000.png), pose 0: 54 points, detected"
    return grey, pixels, np.arange(cols * rows), (cols, rows), (768, 576), title


def scatter() -> pd.DataFrame:
    frames = 30
    offsets = RNG.normal(size=(frames * 4, 3)) * (1e-4, 1e-4, 4e-3)
    return pd.DataFrame(
        {
            "frame": np.repeat(range(frames), 4),
            "dot": np.tile([1, 2, 3, 4], frames),
            "dx_m": offsets[:, 0],
            "dy_m": offsets[:, 1],
            "dz_m": offsets[:, 2],
        }
    )


def running_mean() -> pd.DataFrame:
    frames = np.arange(1, 31)
    table = pd.DataFrame({"frames": frames})
    for dot in (1, 2, 3, 4):
        table[f"dz{dot}_m"] = 4e-3 * RNG.normal(size=30) / np.sqrt(frames)
    table["dz_centre_m"] = table[[f"dz{d}_m" for d in (1, 2, 3, 4)]].mean(axis=1)
    return table


def height() -> pd.DataFrame:
    h = np.linspace(0, 0.1, 11)
    table = pd.DataFrame({"pose": range(11), "height_m": h})
    for dot in (1, 2, 3, 4):
        table[f"dz{dot}_m"] = h + 2e-3 * RNG.normal(size=11)
    table["dZ_m"] = h + 1e-3 * RNG.normal(size=11)
    return table


def tilt() -> pd.DataFrame:
    rad = np.radians(np.linspace(0, 30, 7))
    rise = 0.1 * np.sqrt(2) * np.sin(rad)
    return pd.DataFrame(
        {
            "pose": range(7),
            "tilt_rad": rad,
            "tilt_measured_rad": rad + 1e-3 * RNG.normal(size=7),
            "rise13_m": rise / np.sqrt(2),
            "rise24_m": rise / np.sqrt(2),
            "rise_m": rise,
            "rise_expected_m": rise,
        }
    )


def arm_per_pose(turned: bool) -> pd.DataFrame:
    """calibration.json's ``arm_model.per_pose`` of 28 poses, as kuka2's (`calibrate.arm.pose_changes`)."""
    shift = 1.5 * RNG.normal(size=(28, 3))
    return pd.DataFrame(
        {
            "pose": range(28),
            **{f"d{axis}_mm": shift[:, k] for k, axis in enumerate("xyz")},
            "shift_mm": np.linalg.norm(shift, axis=1),
            "turn_deg": 0.05 * np.abs(RNG.normal(size=28)) if turned else np.zeros(28),
            "loo_px_with": 0.8 + 0.3 * np.abs(RNG.normal(size=28)),
            "loo_px_without": 1.1 + 0.5 * np.abs(RNG.normal(size=28)),
        }
    )


def pose_errors() -> pd.DataFrame:
    """Per method and pose, as `localise.accuracy.pose_errors` gives them (its method names)."""
    names = ["nm_thesis", "nm_thesis_no_distortion", "nm_thesis_ippe_starts", "ippe_square", "appendix_b"]
    distance = np.linspace(0.4, 1.2, POSES)
    return pd.DataFrame(
        [
            {"method": name, "pose": p, "distance_m": d, "err_dots_mm": (k + 1) * d**2, "err_centre_mm": (k + 1) * d}
            for k, name in enumerate(names)
            for p, d in enumerate(distance)
        ]
    )


def convergence() -> pd.DataFrame:
    poses = np.arange(4, 31)
    table = pd.DataFrame({"poses": poses})
    for column, scale in (("tx", 3), ("ty", 2), ("tz", 5), ("rx", 0.3), ("ry", 0.2), ("rz", 0.1)):
        table[f"{column}_{'mm' if column[0] == 't' else 'deg'}"] = scale * 4 / poses
    return table


def view_rms():
    frames = list(range(24))
    return frames, RNG.gamma(4, 0.05, 24), 0.21, "Reprojection error per view, camera estimated from these views"


def residuals():
    pixels = RNG.uniform((0, 0), (1280, 720), size=(2000, 2))
    return pixels, 0.2 * RNG.normal(size=(2000, 2)), (1280, 720), "Residuals over the image"


def rig(setup: str, thumbnail: bool = False):
    """`calibrate.plots.plot_rig`'s inputs for a 7x5 board at 30 mm over 17 poses, 3 rejected: the
    camera fixed above the arm (eye-to-hand), or on the arm looking down at the board (eye-in-hand)."""
    from scipy.spatial.transform import Rotation

    from spotcal.core.camera import Camera

    grid = np.stack(np.meshgrid(np.arange(7), np.arange(5)), -1).reshape(-1, 2) * 0.03
    points = np.column_stack([grid, np.zeros(len(grid))])
    down = Rotation.from_euler("x", 180, degrees=True)
    effector = {}
    for pose in range(POSES):
        tilt = Rotation.from_rotvec(RNG.normal(scale=0.15, size=3))
        matrix = np.eye(4)
        if setup == "eye_to_hand":
            matrix[:3, :3] = tilt.as_matrix()
            matrix[:3, 3] = (0.77, 0.0, 0.2) + RNG.uniform(-0.2, 0.2, 3)
        else:
            matrix[:3, :3] = (tilt * down).as_matrix()
            matrix[:3, 3] = (0.5, 0.0, 0.55) + RNG.uniform(-0.1, 0.1, 3)
        effector[pose] = matrix
    if setup == "eye_to_hand":
        sensor, mount = camera_in_base().matrix, np.eye(4)
    else:
        sensor = np.array([[0, -1, 0, 0.065], [1, 0, 0, 0], [0, 0, 1, 0.035], [0, 0, 0, 1.0]])
        mount = np.eye(4)
        mount[:3, 3] = (0.5, -0.06, 0.0)
    used = list(range(POSES - 3))
    return setup, sensor, mount, effector, used, [POSES - 3, POSES - 2, POSES - 1], points, Camera(), thumbnail


def cases():
    """Each plot function by name (and, where its layout depends on the data, a variant in
    brackets), with a call that draws it on realistic inputs."""
    from spotcal.calibrate import plots as calibrate
    from spotcal.detect import plots as detect
    from spotcal.intrinsics import plots as intrinsics
    from spotcal.localise import plots as localise
    from spotcal.plan import plots as plan
    from spotcal.thesis import plots as thesis

    where = "still_110, 30 frames of a still plate at z ≈ 110 cm"
    study = summarise(pd.read_csv(SHIPPED_STUDY / "table.csv"))
    return {
        "thesis.plot_positions": lambda: thesis.plot_positions(
            by_position()[["cx_m", "cy_m", "cz_m"]].to_numpy(), camera_in_base()
        ),
        "thesis.plot_drift": lambda: thesis.plot_drift(incremental()),
        "thesis.plot_errors": lambda: thesis.plot_errors(incremental()),
        "thesis.plot_error_vs_position": lambda: thesis.plot_error_vs_position(by_position()),
        "thesis.plot_dot_search": lambda: thesis.plot_dot_search(dot_search(), "lab"),
        "calibrate.plot_held_out": lambda: calibrate.plot_held_out(*validation()),
        "calibrate.plot_methods": lambda: calibrate.plot_methods(*methods(1.1)),
        "calibrate.plot_arm_correction": lambda: calibrate.plot_arm_correction(arm_per_pose(False), "affine"),
        "calibrate.plot_arm_correction[turned]": lambda: calibrate.plot_arm_correction(
            arm_per_pose(True), "affine_rotation"
        ),
        "calibrate.plot_rig": lambda: calibrate.plot_rig(*rig("eye_to_hand")),
        "calibrate.plot_rig[eye in hand]": lambda: calibrate.plot_rig(*rig("eye_in_hand")),
        "calibrate.plot_rig[thumbnail]": lambda: calibrate.plot_rig(*rig("eye_to_hand", thumbnail=True)),
        "calibrate.plot_methods[a decade and more apart]": lambda: calibrate.plot_methods(*methods(30.0)),
        "detect.plot_explanation": lambda: detect.plot_explanation(
            explanation(), "testing mode: frame 0 (frames/0000.png), pose 0"
        ),
        "detect.plot_status": lambda: detect.plot_status(frames_table()),
        "detect.plot_board_view": lambda: detect.plot_board_view(*board_view()),
        "intrinsics.plot_view_rms": lambda: intrinsics.plot_view_rms(*view_rms()),
        "intrinsics.plot_residuals": lambda: intrinsics.plot_residuals(*residuals()),
        "localise.plot_scatter": lambda: localise.plot_scatter(scatter(), f"Fig. 13 analogue: {where}"),
        "localise.plot_running_mean": lambda: localise.plot_running_mean(
            running_mean(), f"Fig. 14-16 analogue: {where}"
        ),
        "localise.plot_height": lambda: localise.plot_height(height(), "Fig. 17 analogue: height"),
        "localise.plot_tilt": lambda: localise.plot_tilt(tilt(), "Fig. 18 analogue: tilt"),
        "localise.plot_accuracy": lambda: localise.plot_accuracy(pose_errors(), "Dot positions against truth: lab"),
        "plan.plot_convergence": lambda: plan.plot_convergence(convergence(), Target(), 17, 23),
        "plan.plot_study": lambda: plan.plot_study(study),
    }


# -- what is checked ------------------------------------------------------------------------------


@contextmanager
def drawn_texts():
    """Every Text artist drawn while the block runs, with its window extent (px)."""
    found = []
    draw_text = Text.draw

    def recording(self, renderer):
        draw_text(self, renderer)
        if self.get_visible() and self.get_text().strip():
            found.append((self, self.get_window_extent(renderer)))

    with mock.patch.object(Text, "draw", recording):
        yield found


def overlaps(texts) -> list[str]:
    """Pairs of drawn texts whose boxes share more than `TOLERANCE_PX` in both directions."""
    found = []
    for i, (a, box_a) in enumerate(texts):
        for b, box_b in texts[i + 1 :]:
            if _shared_px(box_a, box_b):
                found.append(f"{a.get_text()!r} overlaps {b.get_text()!r}")
    return found


def _shared_px(a, b) -> bool:
    width = min(a.x1, b.x1) - max(a.x0, b.x0)
    height = min(a.y1, b.y1) - max(a.y0, b.y0)
    return width > TOLERANCE_PX and height > TOLERANCE_PX


def on_other_axes(fig, texts) -> list[str]:
    """Texts that reach into the plotting area of axes other than their own (a y label in its
    neighbour's plot, a figure legend over the data)."""
    areas = [(ax, ax.get_window_extent()) for ax in fig.axes if ax.axison]
    return [
        f"{t.get_text()!r} reaches into axes {fig.axes.index(ax)} ({ax.get_title()!r})"
        for t, box in texts
        for ax, area in areas
        if t.axes is not ax and _shared_px(box, area)
    ]


def outside(fig, texts) -> list[str]:
    """Texts cut off by the figure's edge."""
    box = fig.bbox
    return [
        repr(t.get_text())
        for t, e in texts
        if e.x0 < box.x0 - TOLERANCE_PX
        or e.y0 < box.y0 - TOLERANCE_PX
        or e.x1 > box.x1 + TOLERANCE_PX
        or e.y1 > box.y1 + TOLERANCE_PX
    ]


def unlabelled(fig) -> list[str]:
    """Axes that show data (lines, markers, bars, arrows) without a label on each of their axes."""
    found = []
    for k, ax in enumerate(fig.axes):
        if not ax.axison or not (ax.lines or ax.collections or ax.patches) or ax.get_label() == "<colorbar>":
            continue
        names = ("x", "y", "z") if hasattr(ax, "get_zlabel") else ("x", "y")
        found += [f"axes {k} ({ax.get_title()!r}): no {n} label" for n in names if not _labelled(ax, n)]
    return found


def without_unit(fig) -> list[str]:
    """Axis labels that give no unit in brackets, other than counts and indices (frames, poses, methods)."""
    labels = {getattr(ax, f"get_{n}label")() for ax in fig.axes for n in "xyz" if hasattr(ax, f"get_{n}label")}
    return sorted(text for text in labels if text and not UNIT.search(text) and not COUNT.match(text))


def _labelled(ax, name: str) -> bool:
    """The axis has a label, or shares it with one that has (the bottom row of ``sharex``)."""
    shared = getattr(ax, f"get_shared_{name}_axes")().get_siblings(ax)
    return any(getattr(other, f"get_{name}label")() for other in shared)


def legend_identifiers(fig) -> list[str]:
    legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes)]
    return [t.get_text() for legend in legends if legend for t in legend.get_texts() if IDENTIFIER.search(t.get_text())]


@pytest.mark.parametrize("name", sorted(cases()))
def test_figure_is_legible(name):
    fig = cases()[name]()
    assert isinstance(fig, plt.Figure)
    with drawn_texts() as texts:
        fig.canvas.draw()
    problems = (
        overlaps(texts)
        + on_other_axes(fig, texts)
        + [f"outside the figure: {t}" for t in outside(fig, texts)]
        + unlabelled(fig)
        + [f"axis label without a unit: {t!r}" for t in without_unit(fig)]
        + [f"legend names a code identifier: {t!r}" for t in legend_identifiers(fig)]
    )
    plt.close(fig)
    assert not problems, "\n".join(problems)


def test_every_plot_function_is_drawn_here():
    """Every ``plot_*`` of every ``<stage>/plots.py``, so that a new figure gets checked too."""
    found = set()
    for module in pkgutil.iter_modules(spotcal.__path__):
        try:
            plots = importlib.import_module(f"spotcal.{module.name}.plots")
        except ModuleNotFoundError:
            continue
        found |= {
            f"{module.name}.{n}"
            for n, f in inspect.getmembers(plots, inspect.isfunction)
            if n.startswith("plot_") and f.__module__ == plots.__name__
        }
    assert found == {name.split("[")[0] for name in cases()}


def test_the_checks_catch_what_they_look_for():
    """Touching tick labels, a label in the neighbour's plot, an unlabelled axis, a label without a
    unit and an identifier in a legend are each found."""
    fig, (ax, right) = plt.subplots(1, 2, figsize=(3, 2))
    ax.plot(range(3), label="nm_thesis_ippe_starts")
    ax.set_xticks(range(3), ["a long tick label"] * 3)
    ax.legend()
    right.plot(range(3))
    right.set(xlabel="frame", ylabel="a long label without its unit")
    with drawn_texts() as texts:
        fig.canvas.draw()
    assert overlaps(texts) and unlabelled(fig) and legend_identifiers(fig) == ["nm_thesis_ippe_starts"]
    assert on_other_axes(fig, texts) and without_unit(fig) == ["a long label without its unit"]
    plt.close(fig)
