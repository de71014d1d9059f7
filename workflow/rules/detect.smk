# detect stage (thesis §3.1 for the four-dot plate; boards, points, observations): docs/detection.md.


# Every target: the numbered points of every view (points.csv), every frame's status (frames.csv),
# the §4.2 per-pose rule (detection_poses.csv) and the figures.
rule detect:
    input:
        unpack(session_inputs),
        unpack(named_inputs),
    output:
        frames=report(
            res("{session}", "frames.csv"),
            caption="../report/frames.rst",
            category="Thresholding and segmentation",
            labels={"session": "{session}", "table": "frames.csv"},
        ),
        points=res("{session}", "points.csv"),
        detection_poses=report(
            res("{session}", "detection_poses.csv"),
            caption="../report/detection_poses.rst",
            category="Thresholding and segmentation",
            labels={"session": "{session}", "table": "detection_poses.csv"},
        ),
        figures=res("{session}", "detect_figures.json"),
    params:
        # also when session.yaml is no input (not a regular file inside the session): detect says why
        session_yaml=raw("{session}", "session.yaml"),
    # frames decoded on the job's threads
    threads: shared_threads
    priority: calibration_first
    log:
        log_file("detect"),
    benchmark:
        bench_file("detect")
    conda:
        "../../envs/detect.yaml"
    script:
        "../scripts/detect.py"
