# simulate stage: the digital twin renders each declared session that is missing (docs/simulator.md).


# Any declared session, of any target and either setup; truth_points.csv is every frame's true
# target points (the four-dot plate's dots also as truth_dots.csv, the thesis's own form).
rule simulate:
    output:
        session_yaml=raw("{session}", "session.yaml"),
        poses=raw("{session}", "poses.csv"),
        truth=raw("{session}", "truth.yaml"),
        truth_points=raw("{session}", "truth_points.csv"),
        frames=directory(raw("{session}", "frames")),
    params:
        spec=lambda wildcards: SIMULATED[wildcards.session],
    # only sessions declared under simulated_sessions are ever written; "(?!)" matches nothing
    wildcard_constraints:
        session=simulated_sessions(),
    # frames compressed on the job's threads while the next ones render (same bytes)
    threads: shared_threads
    priority: calibration_first
    log:
        log_file("simulate"),
    benchmark:
        bench_file("simulate")
    conda:
        "../../envs/simulate.yaml"
    script:
        "../scripts/simulate.py"
