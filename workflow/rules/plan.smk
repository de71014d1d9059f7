# plan stage (issue 8, beyond the thesis): docs/planning.md.
PLAN = config.get("plan", {})


# The next arm poses for a calibration session (any target, either setup) and the predicted-1σ
# convergence curve; a board's camera.json is read beside calibration.json (made before it).
rule plan_poses:
    wildcard_constraints:
        session=sessions_of(kind="calibration"),
    input:
        unpack(session_inputs),
        frames=res("{session}", "frames.csv"),
        calibration=res("{session}", "calibration.json"),
    output:
        plan=res("{session}", "plan.csv"),
        figures=res("{session}", "plan_figures.json"),
    params:
        planned=PLAN.get("count"),
        target_mm=PLAN.get("target_mm", 1.0),
        target_deg=PLAN.get("target_deg", 0.1),
        seed=PLAN.get("seed", 0),
        candidates=PLAN.get("candidates", 150),
        hull_margin_m=PLAN.get("hull_margin_m"),
        depth_margin=PLAN.get("depth_margin"),
    priority: calibration_first
    log:
        log_file("plan_poses"),
    benchmark:
        bench_file("plan_poses")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/plan_poses.py"


# Planner vs random vs hand-chosen poses over many seeds (a few minutes on 2 cores); shown in the
# calibration sessions' reports unless config plan: {study: false}.
rule plan_study:
    output:
        figures=str(RESULTS / "plan_study" / "plan_study_figures.json"),
        plot=str(RESULTS / "plan_study" / "plots" / "plan_study.png"),
        table=str(RESULTS / "plan_study" / "tables" / "plan_study.csv"),
        headline=str(RESULTS / "plan_study" / "headline.json"),
    params:
        seeds=PLAN.get("study_seeds", 20),
        criterion=PLAN.get("criterion", "a"),
    threads: 2
    log:
        str(LOGS / "plan_study.log"),
    benchmark:
        str(LOGS / "plan_study.benchmark.tsv")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/plan_study.py"
