"""Figures of the calibrate stage (each returns a Figure): the leave-one-pose-out validation per
pose and every method judged by the poses it did not see."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..core.labels import label


def plot_held_out(per_pose: pd.DataFrame, headline: dict) -> plt.Figure:
    """Each held-out pose's prediction error (`spotcal.calibrate.validation.per_pose`): median and
    largest over its points, pixels above, millimetres below, with the session's median and p95."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True, layout="constrained")
    x = np.arange(len(per_pose))
    for ax, unit in zip(axes, ("px", "mm")):
        ax.bar(x, per_pose[f"{unit}_median"], 0.6, label="median over the pose's points")
        ax.plot(x, per_pose[f"{unit}_max"], "k_", ms=12, label="largest")
        for key, style in (("median", "--"), ("p95", ":")):
            ax.axhline(headline[f"loo_{unit}_{key}"], color="C3", ls=style, lw=1, label=f"all points: {key}")
        ax.set(ylabel=f"error [{unit}]")
    axes[0].set_title("Leave-one-pose-out: each pose predicted from the other poses and its robot reading")
    axes[1].set_xticks(x, [str(p) for p in per_pose["pose"]], rotation=90 if len(x) > 25 else 0)
    axes[1].set(xlabel="held-out pose")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=4, fontsize="small")
    return fig


def plot_methods(methods: dict, recommended: str) -> plt.Figure:
    """Every method's leave-one-pose-out error (median and 95th percentile, pixels), best first;
    the recommended one marked."""
    rows = sorted(
        (
            (m["validation"]["loo_px_median"], m["validation"]["loo_px_p95"], name)
            for name, m in methods.items()
            if "validation" in m
        )
    )
    fig, ax = plt.subplots(figsize=(8, 0.35 * len(rows) + 1.5), layout="constrained")
    y = np.arange(len(rows))
    ax.barh(y, [r[1] for r in rows], 0.6, color="0.8", label="95th percentile")
    ax.barh(y, [r[0] for r in rows], 0.6, color="C0", label="median")
    ax.set_yticks(y, [f"{label(name)} (recommended)" if name == recommended else label(name) for *_, name in rows])
    ax.invert_yaxis()
    spread = max(r[1] for r in rows) / max(min(r[0] for r in rows), 1e-12) if rows else 1.0
    # a log axis only where the methods differ by more than a decade: within one, its minor tick
    # labels crowd (8×10⁻¹, 9×10⁻¹) and bar lengths stop reading as errors
    ax.set(xlabel="held-out prediction error [px]", ylabel="method", xscale="log" if spread > 10 else "linear")
    fig.legend(loc="outside upper center", ncols=2, fontsize="small")
    return fig


def plot_arm_correction(per_pose: pd.DataFrame, name: str) -> plt.Figure:
    """The arm error model ``name`` over the poses (calibration.json ``arm_model.per_pose``): what it
    does to each reading in the base frame (shift in mm along x, y, z and its length; the turn in
    degrees where the model turns readings), and each pose's held-out RMS error with and without it."""
    turns = bool(per_pose["turn_deg"].any())
    fig, axes = plt.subplots(3 if turns else 2, 1, figsize=(8, 8.4 if turns else 6), sharex=True, layout="constrained")
    x = np.arange(len(per_pose))
    for k, axis in enumerate("xyz"):
        axes[0].bar(x + (k - 1) * 0.27, per_pose[f"d{axis}_mm"], 0.27, color=f"C{k}", label=f"shift along base {axis}")
    axes[0].plot(x, per_pose["shift_mm"], "k_", ms=12, label="length of the shift")
    axes[0].axhline(0, color="0.5", lw=0.6)
    axes[0].set(ylabel="correction [mm]")
    axes[0].set_title(f"What the {label(name)} model does to each reading (base frame)")
    if turns:
        axes[1].bar(x, per_pose["turn_deg"], 0.6, color="C4", label="turn of the reading")
        axes[1].set(ylabel="turn [deg]")
    held = axes[-1]
    held.bar(x - 0.2, per_pose["loo_px_without"], 0.4, color="0.7", label="held out, readings as reported")
    held.bar(x + 0.2, per_pose["loo_px_with"], 0.4, color="C9", label="held out, readings corrected")
    held.set(ylabel="held-out RMS [px]", xlabel="pose")
    held.set_xticks(x, [str(p) for p in per_pose["pose"]], rotation=90 if len(x) > 25 else 0)
    handles = [h for ax in axes for h in ax.get_legend_handles_labels()[0]]
    labels = [t for ax in axes for t in ax.get_legend_handles_labels()[1]]
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize="small")
    return fig


# The rig picture's colours: poses the answer used, poses it rejected, the camera's axes x, y, z.
USED, REJECTED, AXES = "C0", "C3", ("tab:red", "tab:green", "tab:blue")


def _apply(matrix, points) -> np.ndarray:
    """Points (..., 3) moved by a 4x4 ``matrix``."""
    return np.asarray(points, float) @ np.asarray(matrix, float)[:3, :3].T + np.asarray(matrix, float)[:3, 3]


def _outline(points_m) -> np.ndarray:
    """The corners (4, 3) of the target's points' bounding rectangle in its own x-y plane (a board's
    edge, the four-dot plate's square), to draw the target as a sheet rather than a cloud."""
    low, high = np.min(points_m, axis=0), np.max(points_m, axis=0)
    z = float(np.mean(np.asarray(points_m)[:, 2]))
    return np.array([[low[0], low[1], z], [high[0], low[1], z], [high[0], high[1], z], [low[0], high[1], z]])


def _frustum(camera, depth_m: float) -> np.ndarray:
    """The image's four corners (4, 3) back-projected to ``depth_m`` in the camera (optical) frame."""
    corners = np.array([[0, 0], [camera.width, 0], [camera.width, camera.height], [0, camera.height]], float)
    rays = np.column_stack([(corners[:, 0] - camera.cx) / camera.fx, (corners[:, 1] - camera.cy) / camera.fy])
    return depth_m * np.column_stack([rays, np.ones(4)])


def _side_view(camera_m, target_m) -> tuple[float, float]:
    """(elevation, azimuth) in degrees of a viewpoint looking across the line from the camera to the
    target (so that the two stand apart on the page), from a little above; of the views that do so
    about as well, the one nearest matplotlib's oblique default (30°, -60°)."""
    v = np.asarray(target_m, float) - np.asarray(camera_m, float)
    v = v / max(float(np.linalg.norm(v)), 1e-12)
    found = []
    for elev in (15.0, 20.0, 25.0, 30.0):
        for azim in np.arange(-180.0, 180.0, 15.0):
            e, a = np.radians(elev), np.radians(azim)
            d = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
            across = float(np.linalg.norm(np.cross(v, d)))  # 1: the camera-target line across the view
            found.append((-round(across, 1), abs(azim + 60), abs(elev - 30), elev, float(azim)))
    return min(found)[3:]


def plot_rig(
    setup: str,
    sensor,
    mount,
    effector_in_base: dict,
    used,
    rejected,
    target_points_m,
    camera,
    thumbnail: bool = False,
) -> plt.Figure:
    """The rig in 3-D, to scale, in the robot's base frame, and as the camera sees it.

    ``setup``: eye_to_hand (``sensor`` camera_in_base, ``mount`` target_in_effector) or eye_in_hand
    (camera_in_effector, target_in_base), 4x4 metres; ``effector_in_base``: pose id -> 4x4 of every
    pose the session has; ``used``, ``rejected``: pose ids; ``target_points_m`` (M, 3) in the
    target frame; ``camera``: intrinsics (width, height, fx, fy, cx, cy) for the frustum and the view.

    Left: the base frame, each pose's effector (used blue, rejected red), the target at each pose
    (eye-to-hand) or fixed (eye-in-hand), and the camera with its frustum reaching as far as the
    target and its optical axes x, y, z. Right: each used pose's target where the camera sees it in
    its image (pinhole, no distortion), the rejected ones dashed. ``thumbnail``: the 3-D view alone,
    drawn to be read at the index's thumbnail size."""
    sensor, mount = np.asarray(sensor, float), np.asarray(mount, float)
    used = [p for p in used if p in effector_in_base]
    rejected = [p for p in rejected if p in effector_in_base and p not in used]
    shown = used + rejected
    outline = _outline(target_points_m)
    eye_to_hand = setup == "eye_to_hand"
    # every shown pose's camera_in_base and target_in_base
    cameras = {p: sensor if eye_to_hand else effector_in_base[p] @ sensor for p in shown}
    targets = {p: effector_in_base[p] @ mount if eye_to_hand else mount for p in shown}
    first = used[0] if used else shown[0]
    camera_m = cameras[first][:3, 3]
    centres = np.array([_apply(targets[p], outline).mean(axis=0) for p in used or shown])
    depth = float(np.median(np.abs(_apply(np.linalg.inv(cameras[first]), centres)[:, 2])))
    depth = depth if depth > 0 else 0.5

    fig = plt.figure(figsize=(3.2, 2.6) if thumbnail else (10, 4.6), layout="constrained")
    grid = fig.add_gridspec(1, 1 if thumbnail else 2, width_ratios=[1] if thumbnail else [1.25, 1])
    ax = fig.add_subplot(grid[0], projection="3d")
    drawn = [np.zeros((1, 3)), camera_m[None]]
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    for poses, colour, name in ((used, USED, "used"), (rejected, REJECTED, "rejected")):
        if not poses:
            continue
        origins = np.array([effector_in_base[p][:3, 3] for p in poses])
        count = f"{len(poses)} pose{'s' * (len(poses) != 1)}"
        ax.scatter(*origins.T, color=colour, s=14, depthshade=False, label=f"effector, {count} {name}")
        drawn.append(origins)
        sheets = [_apply(targets[p], outline) for p in (poses if eye_to_hand else poses[:1])]
        if eye_to_hand or colour == USED:
            label_ = f"target at each pose {name}" if eye_to_hand else "target (fixed)"
            ax.add_collection3d(
                Poly3DCollection(sheets, facecolor=colour, edgecolor=colour, alpha=0.25, lw=0.6, label=label_)
            )
            drawn += sheets
        if not eye_to_hand:  # the camera rides on the effector: its centre at each pose
            centres_ = np.array([cameras[p][:3, 3] for p in poses])
            ax.scatter(*centres_.T, color=colour, marker="^", s=10, depthshade=False)
            drawn.append(centres_)
    # the base frame and the camera: axes labelled, the camera's in the optical convention
    span = np.ptp(np.vstack(drawn), axis=0).max()
    length = 0.12 * span
    for k, colour in enumerate(AXES):
        tip = np.eye(3)[k] * length
        ax.plot(*np.column_stack([np.zeros(3), tip]), color=colour, lw=2)
        ax.text(*(tip * 1.15), "xyz"[k], color=colour, fontsize=9)
    ax.text(0, 0, -0.35 * length, "base", fontsize=9, ha="center", va="top")
    frame = cameras[first]
    corners = _apply(frame, _frustum(camera, depth))
    for corner in corners:
        ax.plot(*np.column_stack([camera_m, corner]), color="0.3", lw=0.8)
    ax.plot(*np.vstack([corners, corners[:1]]).T, color="0.3", lw=0.8, label="camera's field of view")
    drawn.append(corners)
    for k, colour in enumerate(AXES):
        tip = camera_m + frame[:3, k] * length
        ax.plot(*np.column_stack([camera_m, tip]), color=colour, lw=2)
        ax.text(*(camera_m + frame[:3, k] * length * 1.25), "xyz"[k], color=colour, fontsize=9, fontweight="bold")
    ax.scatter(*camera_m, color="k", marker="s", s=30, depthshade=False, label="camera (x right, y down, z ahead)")
    everything = np.vstack(drawn)
    middle, half = (everything.max(axis=0) + everything.min(axis=0)) / 2, np.ptp(everything, axis=0).max() / 2 * 1.05
    ax.set(xlim=(middle[0] - half, middle[0] + half), ylim=(middle[1] - half, middle[1] + half))
    ax.set(zlim=(middle[2] - half, middle[2] + half))
    for axis in "xyz":
        getattr(ax, f"set_{axis}label")(f"{axis} [m]", labelpad=6, fontsize=9)
    ax.locator_params(nbins=4)
    ax.set_box_aspect((1, 1, 1), zoom=1.25 if thumbnail else 1.0)  # to scale: a metre is as long along every axis
    ax.view_init(*_side_view(camera_m, centres.mean(axis=0)))
    ax.tick_params(labelsize=7)
    if thumbnail:  # no axes, ticks or legend at this size: the picture alone
        ax.set_axis_off()
        return fig
    ax.set_title("The rig in the robot's base frame (to scale)", fontsize=10)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", fontsize=7, ncols=3)

    view = fig.add_subplot(grid[1])
    view.add_patch(plt.Rectangle((0, 0), camera.width, camera.height, fill=False, color="0.3", lw=1))
    labelled = []  # where pose numbers stand: a target that lands on another's number stays unnumbered
    for poses, colour, style in ((used, USED, "-"), (rejected, REJECTED, "--")):
        for p in poses:
            inside = _apply(np.linalg.inv(cameras[p]) @ targets[p], outline)
            if np.any(inside[:, 2] <= 0):
                continue  # behind the camera: not in its image
            u = camera.fx * inside[:, 0] / inside[:, 2] + camera.cx
            v = camera.fy * inside[:, 1] / inside[:, 2] + camera.cy
            view.fill(u, v, facecolor=colour, edgecolor=colour, alpha=0.15, ls=style, lw=1, clip_on=True)
            centre = np.array([u.mean(), v.mean()])
            inside_image = 0 <= centre[0] <= camera.width and 0 <= centre[1] <= camera.height
            clear = all(np.abs(centre - other).max() > 0.06 * camera.width for other in labelled)
            if inside_image and clear:
                labelled.append(centre)
                view.text(*centre, str(p), color=colour, fontsize=7, ha="center", va="center")
    margin = 0.08 * camera.width
    view.set(xlim=(-margin, camera.width + margin), ylim=(camera.height + margin, -margin), aspect="equal")
    view.set(xlabel="image u, along camera x → [px]", ylabel="image v, along camera y ↓ [px]")
    view.set_title("From the camera: the target at each pose in the image", fontsize=10)
    view.tick_params(labelsize=7)
    return fig
