# intrinsics stage (issue 13): the camera as session.yaml gives it, or estimated from the session's
# own board views (cv2.calibrateCamera) when it gives none; docs/calibration.md.


rule estimate_intrinsics:
    input:
        unpack(session_inputs),
        frames=res("{session}", "frames.csv"),
        points=res("{session}", "points.csv"),
    output:
        camera_json=res("{session}", "camera.json"),
        figures=res("{session}", "intrinsics_figures.json"),
    priority: calibration_first
    log:
        log_file("estimate_intrinsics"),
    benchmark:
        bench_file("estimate_intrinsics")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/estimate_intrinsics.py"
