# The thesis's own analysis of four-dot sessions (§3.2, §4, §5): the Nelder–Mead dot positions
# (eq. 20–34), Fig. 13–18; for a static session naming a calibration the dot search (Table 2); a
# calibration session's (methods 1–3, the incremental PnP and its metrics, Table 1, Fig. 22–25) runs
# in its calibration job (rules/calibrate.smk), POSITIONS defined there. docs/localisation.md,
# docs/calibration.md ("The thesis's analysis").


rule thesis_static:
    wildcard_constraints:
        session=sessions_of(kind="static", dots=True),
    input:
        unpack(session_inputs),
        frames=res("{session}", "frames.csv"),
        named_calibration=named_calibration,
        truth=truth_inputs,
    output:
        **POSITIONS,
        figures=res("{session}", "thesis_figures.json"),
    priority: calibration_first
    log:
        log_file("thesis_static"),
    benchmark:
        bench_file("thesis_static")
    conda:
        "../../envs/localise.yaml"
    script:
        "../scripts/thesis.py"
