# simulate stage: the digital twin renders each declared session that is missing (docs/simulator.md).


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
        session=simulated(board=False),
    # frames compressed on the job's threads while the next ones render (same bytes)
    threads: shared_threads
    priority: calibration_first
    log:
        log_file("simulate_session"),
    benchmark:
        bench_file("simulate_session")
    conda:
        "../../envs/simulate.yaml"
    script:
        "../scripts/simulate_session.py"


# A declared board session (spotcal-session/2), whose truth per frame is truth_points.csv.
rule simulate_board_session:
    output:
        session_yaml=raw("{session}", "session.yaml"),
        poses=raw("{session}", "poses.csv"),
        truth=raw("{session}", "truth.yaml"),
        truth_points=raw("{session}", "truth_points.csv"),
        frames=directory(raw("{session}", "frames")),
    params:
        spec=lambda wildcards: SIMULATED[wildcards.session],
    wildcard_constraints:
        session=simulated(board=True),
    threads: shared_threads
    priority: calibration_first
    log:
        log_file("simulate_board_session"),
    benchmark:
        bench_file("simulate_board_session")
    conda:
        "../../envs/simulate.yaml"
    script:
        "../scripts/simulate_board_session.py"
