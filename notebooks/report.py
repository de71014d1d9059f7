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

# %% tags=["parameters"]
# The spotcal lab report: one session of the robot–camera calibration after Sakowicz (2009), what
# was measured, used and rejected, the thesis's figures and tables, and where the simulator's truth
# is known how far the answer is from it. Each section shows only where the session's kind has it
# (spotcal.report.sections).
#
# Paths relative to the folder the notebook runs in (the pipeline runs it in results/<session>/);
# these defaults suit JupyterLab opened in notebooks/
session = "lab"
results_dir = "../results"
raw_dir = "../data/raw"
study = False  # whether the run made the simulated planning study (results/plan_study/) for this session

# %%
from spotcal.report import notebook as report
from spotcal.report.results import SessionResults

s = SessionResults.of(session, results_dir, raw_dir)
chosen = report.sections_of(s, study)
report.show_top(s, chosen)

# %%
for section in chosen:
    report.show_section(s, section)
