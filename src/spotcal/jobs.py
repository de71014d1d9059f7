"""What the calibration rules call (workflow/rules/calibrate.smk): a calibration session's calibration
and, in the same Python, what reads it next: a four-dot session's thesis analysis and the next poses
where the session plans. Every job pays its libraries' imports before its work (0.8–1.4 s of CPU
each, docs/workflow.md "Speed"), and these three stages import the same ones (issue 26).

Each stage is called as its own command calls it (`spotcal calibrate`, `thesis`, `plan`), on the
files the rule names; the thesis analysis and the planner read the calibration.json just written.
"""

from __future__ import annotations

from pathlib import Path

from .calibrate.stage import calibrate
from .plan.stage import plan_poses
from .thesis.stage import thesis_analysis

# the thesis analysis's files of a calibration session besides its figures (rule calibrate_thesis*)
THESIS_FILES = ("positions", "pose_positions", "incremental", "thesis")
# the planner's settings the workflow gives (config plan:; rule calibrate_plan*)
PLANNER_SETTINGS = ("planned", "target_mm", "target_deg", "seed", "candidates", "hull_margin_m", "depth_margin")


def calibrate_session(
    session_yaml,
    frames,
    calibration,
    truth=(),
    poses=None,
    thesis_figures=None,
    plan=None,
    plan_figures=None,
    threads=1,
    **calibrate_files,
) -> list[Path]:
    """`calibrate` of a calibration session, then `thesis_analysis` where ``thesis_figures`` is given
    (with the `THESIS_FILES`) and `plan_poses` where ``plan`` is (with ``plan_figures`` and the
    `PLANNER_SETTINGS` given); the other keywords are calibrate's, ``threads`` the job's cores, which
    the calibration shares out (`spotcal.core.parallel`). Returns the files written.

    Bad input in any of them ends the job as it ends that stage's own (`spotcal.problems.guard`),
    after what the stages before it wrote."""
    thesis_files = {name: calibrate_files.pop(name) for name in THESIS_FILES if name in calibrate_files}
    settings = {name: calibrate_files.pop(name) for name in PLANNER_SETTINGS if name in calibrate_files}
    common = {"session_yaml": session_yaml, "frames": frames, "calibration": calibration, "poses": poses}
    written = calibrate(**common, truth=truth, threads=threads, **calibrate_files)
    if thesis_figures is not None:
        written += thesis_analysis(**common, figures=thesis_figures, truth=truth, **thesis_files)
    if plan is not None:
        plan_poses(**common, plan=plan, figures=plan_figures, **settings)
        written += [Path(plan), Path(plan_figures)]
    return written
