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
