# calibrate stage (thesis §4.1, §5 and beyond): one engine for every target and both setups, the
# answer exported for robot software, and its true error where the session has a truth;
# docs/calibration.md, outputs in docs/outputs.md.
#
# A calibration session's job also runs what reads its calibration next, in the same Python
# (spotcal.jobs): a four-dot session's thesis analysis (§3.2, §4, §5; thesis.smk has the static
# sessions') and, where the session has an arm to plan for, the next poses (docs/planning.md). Each
# job pays its libraries' imports before its work, and these three stages import the same ones
# (issue 26; docs/workflow.md, "Speed"). The four rules differ only in what else their job makes.
# The job's threads go to the calibration's independent pieces (leave-one-pose-out refits, the
# noise model's searches, the figures: `spotcal.core.parallel`).
EXPORT = config.get("export", {})

CALIBRATION = dict(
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
)
# the thesis's Nelder-Mead positions (eq. 20-34) of every four-dot session (rule thesis_static's too)
POSITIONS = dict(
    positions=report(
        res("{session}", "positions.csv"),
        caption="../report/positions.rst",
        category="Nelder-Mead positions",
        labels={"session": "{session}", "table": "positions.csv"},
    ),
    pose_positions=report(
        res("{session}", "pose_positions.csv"),
        caption="../report/positions.rst",
        category="Nelder-Mead positions",
        labels={"session": "{session}", "table": "pose_positions.csv"},
    ),
)
# and a calibration session's methods 1-3, the incremental PnP with its metrics (err_curr, err_tot;
# Table 1, Fig. 22-25)
THESIS_OF_CALIBRATION = dict(
    **POSITIONS,
    incremental=report(
        res("{session}", "incremental.csv"),
        caption="../report/incremental.rst",
        category="Incremental PnP and metrics",
        labels={"session": "{session}", "table": "incremental.csv"},
    ),
    thesis=res("{session}", "thesis.json"),
    thesis_figures=res("{session}", "thesis_figures.json"),
)
# the next arm poses (any target, either setup) and the predicted-1σ convergence curve
NEXT_POSES = dict(
    plan=res("{session}", "plan.csv"),
    plan_figures=res("{session}", "plan_figures.json"),
)
EXPORT_SETTINGS = dict(
    frame_id=EXPORT.get("frame_id"),
    child_frame_id=EXPORT.get("child_frame_id", "camera_optical_frame"),
)
# a change of these reruns the session's calibration job, the calibration with it (docs/workflow.md)
PLANNER_SETTINGS = dict(
    planned=PLAN.get("count"),
    target_mm=PLAN.get("target_mm", 1.0),
    target_deg=PLAN.get("target_deg", 0.1),
    seed=PLAN.get("seed", 0),
    candidates=PLAN.get("candidates", 150),
    hull_margin_m=PLAN.get("hull_margin_m"),
    depth_margin=PLAN.get("depth_margin"),
)


# A board session without an arm to plan for (no URDF, no Cartesian readings: a poses.csv the
# calibration then refuses, saying why): the calibration and its export only.
rule calibrate:
    wildcard_constraints:
        session=sessions_of(kind="calibration", dots=False, plans=False),
    input:
        unpack(calibration_inputs),
    output:
        **CALIBRATION,
    params:
        **EXPORT_SETTINGS,
    threads: calibration_threads
    priority: calibration_first
    log:
        log_file("calibrate"),
    benchmark:
        bench_file("calibrate")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/calibrate.py"


rule calibrate_plan:
    wildcard_constraints:
        session=sessions_of(kind="calibration", dots=False, plans=True),
    input:
        unpack(calibration_inputs),
    output:
        **CALIBRATION,
        **NEXT_POSES,
    params:
        **EXPORT_SETTINGS,
        **PLANNER_SETTINGS,
    threads: calibration_threads
    priority: calibration_first
    log:
        log_file("calibrate_plan"),
    benchmark:
        bench_file("calibrate_plan")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/calibrate.py"


# A four-dot session without an arm to plan for (a real rig's, its session.yaml naming no URDF).
rule calibrate_thesis:
    wildcard_constraints:
        session=sessions_of(kind="calibration", dots=True, plans=False),
    input:
        unpack(calibration_inputs),
    output:
        **CALIBRATION,
        **THESIS_OF_CALIBRATION,
    params:
        **EXPORT_SETTINGS,
    threads: calibration_threads
    priority: calibration_first
    log:
        log_file("calibrate_thesis"),
    benchmark:
        bench_file("calibrate_thesis")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/calibrate.py"


rule calibrate_thesis_plan:
    wildcard_constraints:
        session=sessions_of(kind="calibration", dots=True, plans=True),
    input:
        unpack(calibration_inputs),
    output:
        **CALIBRATION,
        **THESIS_OF_CALIBRATION,
        **NEXT_POSES,
    params:
        **EXPORT_SETTINGS,
        **PLANNER_SETTINGS,
    threads: calibration_threads
    priority: calibration_first
    log:
        log_file("calibrate_thesis_plan"),
    benchmark:
        bench_file("calibrate_thesis_plan")
    conda:
        "../../envs/calibrate.yaml"
    script:
        "../scripts/calibrate.py"
