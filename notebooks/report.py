# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # spotcal lab report
#
# One session of the robot–camera calibration after Sakowicz (2009): what was measured, what was
# used and rejected, the thesis's figures and tables, and where the simulator's truth is known, how
# far the answer is from it. Anything a stage has not produced shows as *not available*.

# %% tags=["parameters"]
# the pipeline passes absolute paths; these defaults suit JupyterLab opened in notebooks/
session = "lab"
results_dir = "../results"
raw_dir = "../data/raw"

# %%
from spotcal.report import notebook as report
from spotcal.report.results import SessionResults

s = SessionResults.of(session, results_dir, raw_dir)
report.show_headline(s)

# %% [markdown]
# ## The answer: where the camera is in the robot's base frame
# `camera_in_base` maps camera coordinates to base coordinates (metres); roll-pitch-yaw are
# extrinsic x-y-z angles, φ θ ψ the ZYZ Euler angles of the thesis (Fig. 23).

# %%
report.show_result(s)

# %% [markdown]
# ## Frames and poses used and rejected
# Every frame is accounted for in `frames.csv`; the per-pose rule of §4.2 and the calibration's
# rejection of bad poses are listed with their reasons.

# %%
report.show_rejections(s)

# %% [markdown]
# ## One frame, step by step (thesis §3.1, Fig. 9)

# %%
report.show_figures(s, "detect", "detection figures")

# %% [markdown]
# ## The camera's intrinsics
# As session.yaml gives them, or estimated from the session's own board views (camera.json).

# %%
report.show_camera(s)
report.show_figures(s, "intrinsics", "intrinsics figures (sessions of a board target)")

# %% [markdown]
# ## Dot positions in the camera frame (thesis §3.2, Fig. 13–18)

# %%
report.show_figures(s, "localise", "localisation figures")

# %% [markdown]
# ## Calibration (thesis §4.1, §5: Fig. 22–25, Table 1)

# %%
report.show_figures(s, "calibrate", "calibration figures (calibration sessions)")
report.show_table(s.table("incremental.csv"), "Table 1: incremental calibration (incremental.csv)")

# %% [markdown]
# ## Dot search (thesis §5.2.2, Table 2)

# %%
report.show_figures(s, "dot_search", "dot-search validation (static sessions naming a calibration)")

# %% [markdown]
# ## Next poses and when to stop (beyond the thesis, §5.5)

# %%
report.show_figures(s, "plan", "pose planning (calibration sessions)")
report.show_table(s.table("plan.csv"), "Proposed next poses and predicted 1σ (plan.csv)")

# %% [markdown]
# ### How many poses, and which: the simulated study
# Planner-chosen poses against random reachable ones and a thesis-like hand spread, true error
# against the number of poses over many seeds (`results/plan_study/`, docs/planning.md).

# %%
if s.kind == "calibration":
    report.show_study(s)

# %% [markdown]
# ## Tables

# %%
report.show_tables(s)

# %% [markdown]
# ## Accuracy against truth (simulated sessions)

# %%
report.show_truth(s)
