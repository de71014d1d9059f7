"""``spotcal plan``: propose the next arm poses that most reduce the predicted covariance of
camera_in_base, and say when the predicted 1σ meets the target (docs/planning.md)."""

from __future__ import annotations

from pathlib import Path

from .problems import guard

CONVERGENCE_PLOT = "plots/plan_convergence.png"


def add_arguments(parser) -> None:
    parser.add_argument("--session", type=Path, required=True, help="session folder (data/raw/<name>)")
    parser.add_argument("--results", type=Path, help="the session's results folder (default results/<name>)")
    parser.add_argument("--count", type=int, help="poses to propose (default: until the target is met, at most 20)")
    parser.add_argument("--target-mm", type=float, default=1.0, help="stop when every translation 1σ is below this")
    parser.add_argument("--target-deg", type=float, default=0.1, help="and every rotation 1σ below this")
    parser.add_argument("--seed", type=int, default=0, help="seed of the candidate poses drawn")
    parser.add_argument("--candidates", type=int, default=150, help="candidate poses to choose from")
    parser.add_argument("--criterion", choices=("a", "d"), default="a",
                        help="a: A-optimal in target units (default); d: D-optimal")
    parser.add_argument("--out", type=Path, help="plan table (default <results>/plan.csv)")


def plan_stage(session_dir, results_dir, out_csv, count, target, seed: int = 0, candidates: int = 150,
               criterion: str = "a") -> list[str]:
    """Plan inside the problems.csv guard; write plan.csv, the convergence plot and its manifest."""
    from .io import write_csv, write_json
    from .plan.stage import plan_session, plan_table
    from .plots import save_figure
    from .plots.plan import plot_convergence
    from .session import load_session

    results_dir = Path(results_dir)
    with guard("plan", results_dir / "problems.csv", Path(session_dir).name):
        session = load_session(session_dir)
        plan = plan_session(session, results_dir, count, target, seed, candidates, criterion)
        write_csv(out_csv, plan_table(plan, session))
        save_figure(plot_convergence(plan.curve, target, len(plan.session_effector_in_base), plan.enough_at),
                    results_dir / CONVERGENCE_PLOT)
        write_json(results_dir / "plan_figures.json", [{
            "file": CONVERGENCE_PLOT, "title": "Predicted 1σ of camera_in_base: the session's poses, then the planned ones",
            "caption": f"Predicted from the calibration's noise model ({plan.sources['noise']}) at camera_in_base from "
                       f"{plan.sources['camera_in_base']}; dashed: the stopping rule's target "
                       f"({target.translation_mm:g} mm, {target.rotation_deg:g} deg per component)."}])
    return _summary(plan, target)


def _summary(plan, target) -> list[str]:
    last = plan.curve.iloc[-1]
    lines = [f"camera_in_base from {plan.sources['camera_in_base']}; noise: {plan.sources['noise']}",
             f"{len(plan.session_effector_in_base)} session poses, {len(plan.planned)} planned; predicted 1σ after "
             f"{int(last['poses'])}: translation {max(last['tx_mm'], last['ty_mm'], last['tz_mm']):.3f} mm, "
             f"rotation {max(last['rx_deg'], last['ry_deg'], last['rz_deg']):.4f} deg (largest component)"]
    if plan.enough_at is None:
        lines.append(f"target {target.translation_mm:g} mm / {target.rotation_deg:g} deg not met yet: take more poses")
    else:
        lines.append(f"enough: the target is met after {plan.enough_at} poses")
    return lines


def run(args) -> int:
    from .plan.planner import Target

    results = args.results or Path("results") / args.session.name
    out = args.out or results / "plan.csv"
    target = Target(args.target_mm, args.target_deg)
    for line in plan_stage(args.session, results, out, args.count, target, args.seed, args.candidates, args.criterion):
        print(line)
    print(out)
    return 0
