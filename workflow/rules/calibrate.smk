# calibrate stage (thesis §4.1, §5): docs/calibration.md, outputs in docs/outputs.md.
rule calibrate_camera:
    wildcard_constraints:
        session=sessions_of(points=False),
    input:
        unpack(session_inputs),
        frames=res("{session}", "frames.csv"),
        pose_positions=res("{session}", "pose_positions.csv"),
    output:
        calibration=report(
            res("{session}", "calibration.json"),
            caption="../report/calibration.rst",
            category="Calibration",
            labels={"session": "{session}", "table": "calibration.json"},
        ),
        incremental=report(
            res("{session}", "incremental.csv"),
            caption="../report/incremental.rst",
            category="Calibration",
            labels={"session": "{session}", "table": "incremental.csv"},
        ),
        ros=res("{session}", "camera_in_base.ros.yaml"),
        matrix=res("{session}", "camera_in_base.txt"),
    priority: calibration_first
    log:
        log_file("calibrate_camera"),
    benchmark:
        bench_file("calibrate_camera")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/calibrate_camera.py"


# The true error of every method against truth.yaml's camera_in_base (simulated, or measured say
# by a laser tracker), and the ideal-estimator bounds where truth_dots.csv gives the true dots too.
rule calibrate_accuracy:
    wildcard_constraints:
        session=sessions_of(points=False),
    input:
        unpack(session_inputs),
        frames=res("{session}", "frames.csv"),
        calibration=res("{session}", "calibration.json"),
        truth=raw("{session}", "truth.yaml"),
        truth_dots=truth_dots_input,
    output:
        accuracy=res("{session}", "accuracy.json"),
    priority: calibration_first
    log:
        log_file("calibrate_accuracy"),
    benchmark:
        bench_file("calibrate_accuracy")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/calibrate_accuracy.py"


# Fig. 22-25, Table 1 (+ the accuracy table where there is truth) and calibrate_figures.json.
rule calibrate_figures:
    wildcard_constraints:
        session=sessions_of(points=False),
    input:
        unpack(session_inputs),
        pose_positions=res("{session}", "pose_positions.csv"),
        calibration=res("{session}", "calibration.json"),
        incremental=res("{session}", "incremental.csv"),
        accuracy=lambda w: [res(w.session, "accuracy.json")] if has_truth(w.session) else [],
    output:
        figures=res("{session}", "calibrate_figures.json"),
    priority: calibration_first
    log:
        log_file("calibrate_figures"),
    benchmark:
        bench_file("calibrate_figures")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/calibrate_figures.py"


# Table 2: a static session with a `calibration:` key, mapped with that session's camera_in_base
# (none when the key names no calibration session of this run: the stage says so).
rule calibrate_dot_search:
    input:
        unpack(session_inputs),
        pose_positions=res("{session}", "pose_positions.csv"),
        calibration=named_calibration,
    output:
        figures=res("{session}", "dot_search_figures.json"),
    priority: calibration_first
    log:
        log_file("calibrate_dot_search"),
    benchmark:
        bench_file("calibrate_dot_search")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/calibrate_dot_search.py"


# Any target, either setup (the calibration engine): the sensor, the target's mount, every method
# judged by leave-one-pose-out; docs/calibration.md, "Any target".
rule calibrate_points:
    wildcard_constraints:
        session=sessions_of(points=True),
    input:
        unpack(session_inputs),
        points=res("{session}", "points.csv"),
        camera=res("{session}", "camera.json"),
    output:
        calibration=res("{session}", "calibration.json"),
        ros=res("{session}", "camera_pose.ros.yaml"),
        matrix=res("{session}", "camera_pose.txt"),
        figures=res("{session}", "calibrate_figures.json"),
    priority: calibration_first
    log:
        log_file("calibrate_points"),
    benchmark:
        bench_file("calibrate_points")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/calibrate_points.py"


# The true error of every method's sensor and mount: sessions of any target with truth.
rule calibrate_points_accuracy:
    wildcard_constraints:
        session=sessions_of(points=True),
    input:
        unpack(session_inputs),
        calibration=res("{session}", "calibration.json"),
        truth=raw("{session}", "truth.yaml"),
        truth_points=raw("{session}", "truth_points.csv"),
    output:
        accuracy=res("{session}", "accuracy.json"),
    priority: calibration_first
    log:
        log_file("calibrate_points_accuracy"),
    benchmark:
        bench_file("calibrate_points_accuracy")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/calibrate_points_accuracy.py"
