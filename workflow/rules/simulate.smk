# simulate stage: the digital twin renders each declared session that is missing (docs/simulator.md).
import re


rule simulate_session:
    output:
        session_yaml=raw("{session}", "session.yaml"),
        poses=raw("{session}", "poses.csv"),
        truth=raw("{session}", "truth.yaml"),
        truth_dots=raw("{session}", "truth_dots.csv"),
        frames=directory(raw("{session}", "frames")),
    params:
        spec=lambda wildcards: SIMULATED[wildcards.session],
    # only sessions declared under simulated_sessions are ever written; "(?!)" matches nothing
    wildcard_constraints:
        session="|".join(re.escape(name) for name in sorted(SIMULATED)) or "(?!)",
    log:
        log_file("simulate_session"),
    benchmark:
        bench_file("simulate_session")
    conda:
        "../../envs/simulate.yaml"
    script:
        "../scripts/simulate_session.py"
