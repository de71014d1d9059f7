# export stage (issue 16): the answer of every calibration session in the forms robot software takes.
EXPORT = config.get("export", {})


rule export_answer:
    input:
        calibration=res("{session}", "calibration.json"),
    output:
        launch=res("{session}", "export/static_transform.launch.py"),
        command=res("{session}", "export/static_transform.sh"),
        pose_yaml=res("{session}", "export/camera_pose.yaml"),
        controller=res("{session}", "export/controller.yaml"),
        readme=res("{session}", "export/README.txt"),
    params:
        frame_id=EXPORT.get("frame_id"),
        child_frame_id=EXPORT.get("child_frame_id", "camera_optical_frame"),
    priority: calibration_first
    log:
        log_file("export_answer"),
    benchmark:
        bench_file("export_answer")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/export_answer.py"
