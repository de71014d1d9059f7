"""What the plan rules call: plan_study (workflow/rules/plan.smk) and the calibration job's planning
(`plan_poses`, by `spotcal.jobs`: rules/calibrate.smk), exactly their inputs and outputs."""

from __future__ import annotations

from dataclasses import replace
from importlib import resources
from pathlib import Path

from ..core.cache import cached
from ..core.tables import write_csv
from ..problems import guard
from ..session.load import load_session
from .figures import write_plan_figures, write_study
from .next_poses import Plan, Rig, plan_session, plan_table
from .planner import Target

# The study of the default configuration, computed once and shipped (tests/plan/test_shipped_study.py
# computes it anew and compares; benchmarks/plan.py --ship writes it).
SHIPPED_STUDY = Path(str(resources.files("spotcal.plan") / "shipped_study"))


def plan_poses(
    session_yaml,
    frames,
    calibration,
    plan,
    figures,
    poses=None,
    planned: int | None = None,
    target_mm: float = 1.0,
    target_deg: float = 0.1,
    seed: int = 0,
    candidates: int = 150,
    criterion: str = "a",
    robot: str | None = None,
    robot_frame: str | None = None,
    camera=None,
    hull_margin_m: float | None = None,
    depth_margin: float | None = None,
) -> list[str]:
    """plan.csv (the next poses and the predicted 1σ after each), the convergence plot and
    plan_figures.json; returns the summary lines `spotcal plan` prints. ``planned``: how many poses
    to propose (None: until the predicted 1σ meets the target).

    ``frames``, ``calibration``: the session's frames.csv and calibration.json, used where they exist.
    ``robot``, ``robot_frame``, ``camera``: what the session does not state; ``hull_margin_m``,
    ``depth_margin``: how far a board's candidates may go beyond the session's poses (`next_poses.Rig`;
    None: its defaults).
    """
    folder = Path(session_yaml).parent
    target = Target(target_mm, target_deg)
    with guard("plan", Path(plan).parent / "problems.csv", folder.name):
        session = load_session(folder)
        margins = {"hull_margin_m": hull_margin_m, "depth_margin": depth_margin}
        rig = Rig(robot, robot_frame, None if camera is None else Path(camera))
        rig = replace(rig, **{k: float(v) for k, v in margins.items() if v is not None})
        proposal = plan_session(session, calibration, frames, planned, target, seed, candidates, criterion, rig)
        write_csv(plan, plan_table(proposal, session))
        write_plan_figures(proposal, target, figures)
    return summary_lines(proposal, target)


def summary_lines(plan: Plan, target: Target) -> list[str]:
    last = plan.curve.iloc[-1]
    lines = [
        f"{plan.sources.get('sensor', 'camera_in_base')} from {plan.sources['camera_in_base']}; "
        f"noise: {plan.sources['noise']}"
        + (f"; arm model: {plan.sources['arm_model']}" if "arm_model" in plan.sources else ""),
        f"{len(plan.session_effector_in_base)} session poses, {len(plan.planned)} planned; predicted 1σ after "
        f"{int(last['poses'])}: translation {max(last['tx_mm'], last['ty_mm'], last['tz_mm']):.3f} mm, "
        f"rotation {max(last['rx_deg'], last['ry_deg'], last['rz_deg']):.4f} deg (largest component)",
    ]
    if plan.enough_at is None:
        lines.append(f"target {target.translation_mm:g} mm / {target.rotation_deg:g} deg not met yet: take more poses")
    else:
        lines.append(f"enough: the target is met after {plan.enough_at} poses")
    return lines


def plan_study(
    figures,
    plot,
    table,
    headline,
    seeds: int = 20,
    criterion: str = "a",
    threads: int = 1,
    detection_px: tuple[float, float] | None = None,
    first_seed: int = 0,
) -> dict:
    """The simulated planner study (results/plan_study/): its table, headline, figure and manifest;
    returns the headline. Shipped for the default configuration; for another, computed on ``threads``
    processes once per configuration and code version, then read from the user's cache
    (`spotcal.core.cache`)."""
    given_px = None if detection_px is None else [float(v) for v in detection_px]
    parameters = {"seeds": seeds, "criterion": criterion, "detection_px": given_px, "first_seed": first_seed}

    # the study's simulator and detector here only: plan_poses (and the command line) never need them
    from .study import study_results, summarise

    def compute():
        results, _, document = study_results(seeds, threads, criterion, detection_px, first_seed)
        return results, document

    results, document = cached("plan_study", parameters, "spotcal.plan.study", compute, SHIPPED_STUDY)
    write_study(results, summarise(results), document, table, headline, plot, figures)
    return document
