"""Planning figures: the predicted-1σ convergence curve with the stopping rule, and the study."""

from __future__ import annotations

import matplotlib.pyplot as plt

STRATEGY_STYLE = {
    "planner": ("tab:blue", "planner (greedy, predicted covariance)"),
    "random": ("tab:orange", "random reachable poses"),
    "hand": ("tab:green", "thesis-like hand-chosen spread"),
}
PANELS = (("tx_mm", "ty_mm", "tz_mm"), ("rx_deg", "ry_deg", "rz_deg"))


def plot_convergence(
    curve, target, session_poses: int, enough_at: int | None, sensor: str = "camera_in_base"
) -> plt.Figure:
    """Predicted 1σ of the ``sensor`` pose (camera_in_base, or camera_in_effector eye-in-hand) per
    component after each pose (plan.csv), log scale.

    Poses up to ``session_poses`` are the session's own; later ones are the planned ones.
    """
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharex=True, layout="constrained")
    limits = (target.translation_mm, target.rotation_deg)
    for ax, columns, limit, unit in zip(axes, PANELS, limits, ("mm", "deg")):
        for column in columns:
            ax.plot(curve["poses"], curve[column], marker=".", label=column.split("_")[0])
        ax.axhline(limit, color="k", ls="--", lw=1, label=f"target {limit:g} {unit}")
        if session_poses:
            ax.axvspan(0.5, session_poses + 0.5, color="0.9", label="session's poses")
        if enough_at is not None:
            ax.axvline(enough_at, color="tab:red", lw=1, label=f"enough at {enough_at} poses")
        ax.set_yscale("log")
        ax.set_xlabel("poses")
        ax.set_ylabel(f"predicted 1σ [{unit}]")
        ax.legend(fontsize=7)
    parent = sensor.split("_in_")[-1]
    axes[0].set_title(f"translation of {sensor} ({parent} axes)", fontsize=9)
    axes[1].set_title(f"rotation of {sensor} (about {parent} axes)", fontsize=9)
    return fig


def plot_study(summary, planner_poses: int = 8, random_poses: int = 17) -> plt.Figure:
    """Median true error (quartile band) against poses per strategy; dotted: random at ``random_poses``."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharex=True, layout="constrained")
    for ax, column, unit in zip(axes, ("translation_error_mm", "rotation_error_deg"), ("mm", "deg")):
        for strategy, part in summary.groupby("strategy", sort=True):
            colour, label = STRATEGY_STYLE.get(strategy, ("k", strategy))
            ax.plot(part["poses"], part[f"{column}_median"], marker="o", ms=3, color=colour, label=label)
            ax.fill_between(part["poses"], part[f"{column}_p25"], part[f"{column}_p75"], color=colour, alpha=0.15)
        reference = summary[(summary["strategy"] == "random") & (summary["poses"] == random_poses)]
        if len(reference):
            ax.axhline(
                float(reference[f"{column}_median"].iloc[0]),
                color="tab:orange",
                ls=":",
                lw=1,
                label=f"random, {random_poses} poses (median)",
            )
        ax.axvline(planner_poses, color="0.6", lw=0.8)
        ax.set_xlabel("poses")
        ax.set_ylabel(f"true error of camera_in_base [{unit}]")
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=7)
    seeds = int(summary["seeds"].max()) if len(summary) else 0
    axes[0].set_title(f"position error (median, quartiles; {seeds} seeds)", fontsize=9)
    axes[1].set_title("rotation error angle", fontsize=9)
    return fig
