# detect stage (thesis §3.1): docs/detection.md, outputs in docs/outputs.md.


rule detect_dots:
    wildcard_constraints:
        session=sessions_of(points=False),
    input:
        unpack(session_inputs),
    output:
        frames=report(
            res("{session}", "frames.csv"),
            caption="../report/frames.rst",
            category="Detection",
            labels={"session": "{session}", "table": "frames.csv"},
        ),
        detection_poses=report(
            res("{session}", "detection_poses.csv"),
            caption="../report/detection_poses.rst",
            category="Detection",
            labels={"session": "{session}", "table": "detection_poses.csv"},
        ),
        figures=res("{session}", "detect_figures.json"),
        steps=res("{session}", "plots/detect_steps.png"),
    params:
        # also when session.yaml is no input (not a regular file inside the session): detect says why
        session_yaml=raw("{session}", "session.yaml"),
    # frames decoded on the job's threads
    threads: shared_threads
    priority: calibration_first
    log:
        log_file("detect_dots"),
    benchmark:
        bench_file("detect_dots")
    conda:
        "../../envs/detect.yaml"
    script:
        "../scripts/detect_dots.py"


# Any other target (boards, points, or observations given): the numbered points of every view.
rule detect_points:
    wildcard_constraints:
        session=sessions_of(points=True),
    input:
        unpack(session_inputs),
        unpack(named_inputs),
    output:
        frames=res("{session}", "frames.csv"),
        points=res("{session}", "points.csv"),
        figures=res("{session}", "detect_figures.json"),
    priority: calibration_first
    log:
        log_file("detect_points"),
    benchmark:
        bench_file("detect_points")
    conda:
        "../../envs/detect.yaml"
    script:
        "../scripts/detect_points.py"
