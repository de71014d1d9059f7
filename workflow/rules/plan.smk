# plan stage (issue 8, beyond the thesis): docs/planning.md. A calibration session's next poses are
# planned in its calibration job (rules/calibrate.smk).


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
