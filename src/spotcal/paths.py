"""A session's files under the names the workflow's rules give them (workflow/rules/*.smk), for
running a stage outside Snakemake: the command line, benchmarks and tests call
``stage(**rule_files(rule, raw, results))`` as a rule's script calls it with its inputs and outputs.
"""

from __future__ import annotations

from pathlib import Path

# rule -> keyword -> ("raw" | "results", file name); tests/workflow/test_paths.py checks them against the rules
# (detect_points and estimate_intrinsics: rules proposed for spotcal-session/2, not yet in workflow/rules)
RULES = {
    "detect_dots": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "detection_poses": ("results", "detection_poses.csv"),
        "figures": ("results", "detect_figures.json"),
        "steps": ("results", "plots/detect_steps.png"),
    },
    "detect_points": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "points": ("results", "points.csv"),
        "figures": ("results", "detect_figures.json"),
    },
    "estimate_intrinsics": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "points": ("results", "points.csv"),
        "camera_json": ("results", "camera.json"),
        "figures": ("results", "intrinsics_figures.json"),
    },
    "localise_dots": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "positions": ("results", "positions.csv"),
        "pose_positions": ("results", "pose_positions.csv"),
    },
    "localise_figures": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "positions": ("results", "positions.csv"),
        "pose_positions": ("results", "pose_positions.csv"),
        "figures": ("results", "localise_figures.json"),
    },
    "calibrate_camera": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "pose_positions": ("results", "pose_positions.csv"),
        "calibration": ("results", "calibration.json"),
        "incremental": ("results", "incremental.csv"),
        "ros": ("results", "camera_in_base.ros.yaml"),
        "matrix": ("results", "camera_in_base.txt"),
    },
    "calibrate_accuracy": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "calibration": ("results", "calibration.json"),
        "truth": ("raw", "truth.yaml"),
        "truth_dots": ("raw", "truth_dots.csv"),
        "accuracy": ("results", "accuracy.json"),
    },
    "calibrate_figures": {
        "session_yaml": ("raw", "session.yaml"),
        "pose_positions": ("results", "pose_positions.csv"),
        "calibration": ("results", "calibration.json"),
        "incremental": ("results", "incremental.csv"),
        "figures": ("results", "calibrate_figures.json"),
    },
    "calibrate_dot_search": {
        "session_yaml": ("raw", "session.yaml"),
        "pose_positions": ("results", "pose_positions.csv"),
        "figures": ("results", "dot_search_figures.json"),
    },
    "calibrate_points": {
        "session_yaml": ("raw", "session.yaml"),
        "points": ("results", "points.csv"),
        "camera": ("results", "camera.json"),
        "calibration": ("results", "calibration.json"),
        "ros": ("results", "camera_pose.ros.yaml"),
        "matrix": ("results", "camera_pose.txt"),
        "figures": ("results", "calibrate_figures.json"),
    },
    "calibrate_points_accuracy": {
        "session_yaml": ("raw", "session.yaml"),
        "calibration": ("results", "calibration.json"),
        "truth": ("raw", "truth.yaml"),
        "truth_points": ("raw", "truth_points.csv"),
        "accuracy": ("results", "accuracy.json"),
    },
    "export_answer": {
        "calibration": ("results", "calibration.json"),
        "launch": ("results", "export/static_transform.launch.py"),
        "command": ("results", "export/static_transform.sh"),
        "pose_yaml": ("results", "export/camera_pose.yaml"),
        "controller": ("results", "export/controller.yaml"),
        "readme": ("results", "export/README.txt"),
    },
    "plan_poses": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "calibration": ("results", "calibration.json"),
        "plan": ("results", "plan.csv"),
        "figures": ("results", "plan_figures.json"),
    },
}


def rule_files(rule: str, raw, results) -> dict[str, Path]:
    """The keyword paths of ``rule``'s stage function for the session in folder ``raw`` whose
    results go to folder ``results`` (both the session's own folders, not their parents)."""
    roots = {"raw": Path(raw), "results": Path(results)}
    return {key: roots[root] / name for key, (root, name) in RULES[rule].items()}
