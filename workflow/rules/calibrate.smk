# calibrate stage (thesis §4.1, §5 and beyond): one engine for every target and both setups, the
# answer exported for robot software, and its true error where the session has a truth;
# docs/calibration.md, outputs in docs/outputs.md.
EXPORT = config.get("export", {})


rule calibrate:
    wildcard_constraints:
        session=sessions_of(kind="calibration"),
    input:
        unpack(session_inputs),
        frames=res("{session}", "frames.csv"),
        points=res("{session}", "points.csv"),
        camera=camera_input,
        truth=truth_inputs,
    output:
        calibration=report(
            res("{session}", "calibration.json"),
            caption="../report/calibration.rst",
            category="Incremental PnP and metrics",
            labels={"session": "{session}", "table": "calibration.json"},
        ),
        ros=res("{session}", "camera_pose.ros.yaml"),
        matrix=res("{session}", "camera_pose.txt"),
        figures=res("{session}", "calibrate_figures.json"),
        launch=res("{session}", "export/static_transform.launch.py"),
        command=res("{session}", "export/static_transform.sh"),
        pose_yaml=res("{session}", "export/camera_pose.yaml"),
        controller=res("{session}", "export/controller.yaml"),
        readme=res("{session}", "export/README.txt"),
        arm_correction=res("{session}", "export/arm_correction.yaml"),
    params:
        frame_id=EXPORT.get("frame_id"),
        child_frame_id=EXPORT.get("child_frame_id", "camera_optical_frame"),
    # the leave-one-pose-out refits and the figures on the job's threads (`spotcal.core.parallel`)
    threads: shared_threads
    priority: calibration_first
    log:
        log_file("calibrate"),
    benchmark:
        bench_file("calibrate")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/calibrate.py"
