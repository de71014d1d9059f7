# simulate stage: the digital twin renders each declared session that is missing (docs/simulator.md).
import re


def simulated_pattern():
    """Only sessions declared in config simulated_sessions are ever written by this rule."""
    return "|".join(re.escape(name) for name in sorted(SIMULATED)) or "(?!)"


rule simulate_session:
    output:
        session_yaml=raw("{session}", "session.yaml"),
        poses=raw("{session}", "poses.csv"),
        truth=raw("{session}", "truth.yaml"),
        truth_dots=raw("{session}", "truth_dots.csv"),
        frames=directory(raw("{session}", "frames")),
    params:
        spec=lambda wildcards: SIMULATED[wildcards.session],
    wildcard_constraints:
        session=simulated_pattern(),
    log:
        log_file("simulate"),
    benchmark:
        bench_file("simulate")
    conda:
        "../../envs/simulate.yaml"
    script:
        "../scripts/simulate.py"
