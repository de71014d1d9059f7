# intrinsics stage (issue 13): the camera as session.yaml gives it, or estimated from the session's
# own views (cv2.calibrateCamera) when it gives none; docs/calibration.md. The four-dot plate's
# sessions state their camera.


rule intrinsics:
    wildcard_constraints:
        session=sessions_of(dots=False),
    input:
        unpack(session_inputs),
        frames=res("{session}", "frames.csv"),
        points=res("{session}", "points.csv"),
    output:
        camera_json=res("{session}", "camera.json"),
        figures=res("{session}", "intrinsics_figures.json"),
    priority: calibration_first
    log:
        log_file("intrinsics"),
    benchmark:
        bench_file("intrinsics")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/intrinsics.py"
