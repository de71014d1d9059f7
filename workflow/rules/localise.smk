# localise stage (thesis §3.2): docs/localisation.md, outputs in docs/outputs.md.


rule localise_dots:
    input:
        unpack(session_inputs),
        frames=res("{session}", "frames.csv"),
    output:
        positions=report(
            res("{session}", "positions.csv"),
            caption="../report/positions.rst",
            category="Localisation",
            labels={"session": "{session}", "table": "positions.csv"},
        ),
        pose_positions=report(
            res("{session}", "pose_positions.csv"),
            caption="../report/positions.rst",
            category="Localisation",
            labels={"session": "{session}", "table": "pose_positions.csv"},
        ),
    priority: calibration_first
    log:
        log_file("localise_dots"),
    benchmark:
        bench_file("localise_dots")
    conda:
        "../../envs/localise.yaml"
    script:
        "../scripts/localise_dots.py"


# Fig. 13-16 (still plate), Fig. 17 (height), Fig. 18 (tilt) for static sessions, and the
# accuracy against truth for simulated ones; which apply is read from the session itself.
rule localise_figures:
    input:
        unpack(session_inputs),
        frames=res("{session}", "frames.csv"),
        positions=res("{session}", "positions.csv"),
        pose_positions=res("{session}", "pose_positions.csv"),
        truth=lambda w: truth_inputs(w.session),
    output:
        figures=res("{session}", "localise_figures.json"),
    priority: calibration_first
    log:
        log_file("localise_figures"),
    benchmark:
        bench_file("localise_figures")
    conda:
        "../../envs/localise.yaml"
    script:
        "../scripts/localise_figures.py"
