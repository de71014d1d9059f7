"""spotcal.jobs, what the calibration rules run (issue 26): a four-dot session's calibration, the
thesis's analysis and the next poses in one Python write what the three stages write when called
one after another, as their own rules and commands call them."""

import filecmp

from spotcal.calibrate.stage import calibrate
from spotcal.detect.stage import detect
from spotcal.jobs import calibrate_session
from spotcal.paths import rule_files
from spotcal.plan.stage import plan_poses
from spotcal.thesis.stage import thesis_analysis

QUICK = {"bootstrap": 10}  # calibrate's
PLANNER = {"planned": 2, "candidates": 20}


def job_files(session, out) -> dict:
    """The keywords of rule calibrate_thesis_plan: calibrate's, the thesis's and the planner's files,
    the latter two's figures under their own names."""
    thesis = rule_files("thesis_calibration", session, out)
    plan = rule_files("plan_poses", session, out)
    return {
        **rule_files("calibrate", session, out),
        **{key: thesis[key] for key in ("positions", "pose_positions", "incremental", "thesis")},
        "thesis_figures": thesis["figures"],
        "plan": plan["plan"],
        "plan_figures": plan["figures"],
    }


def files_of(folder) -> set[str]:
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file() and ".lock" not in p.name}


def test_the_calibration_job_writes_what_the_three_stages_write_apart(make_session, tmp_path):
    session = make_session("lab", 3, poses=6, frames=2)
    apart, together = tmp_path / "apart" / "lab", tmp_path / "together" / "lab"  # plan_figures.json names the folder
    for out in (apart, together):
        detect(**{**rule_files("detect", session, out), "figures": None})
    calibrate(**rule_files("calibrate", session, apart), **QUICK)
    thesis_analysis(**rule_files("thesis_calibration", session, apart))
    plan_poses(**rule_files("plan_poses", session, apart), **PLANNER)

    written = calibrate_session(**job_files(session, together), **QUICK, **PLANNER)

    assert {p.name for p in written} >= {"calibration.json", "thesis.json", "incremental.csv", "plan.csv"}
    assert files_of(together) == files_of(apart)
    different = [name for name in sorted(files_of(apart)) if not filecmp.cmp(apart / name, together / name, False)]
    assert not different
