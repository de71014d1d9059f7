"""A session's files under the names the workflow's rules give them (workflow/rules/*.smk), for
running a stage outside Snakemake: the command line, benchmarks and tests call
``stage(**rule_files(rule, raw, results))`` as a rule's script calls it with its inputs and outputs.
"""

from __future__ import annotations

from pathlib import Path

# rule -> keyword -> ("raw" | "results", file name); tests/workflow/test_paths.py checks them against the
# rules. thesis_calibration and plan_poses are no rules of their own: a calibration session's job runs
# them after its calibration (spotcal.jobs), its rule naming their figures thesis_figures, plan_figures.
EXPORT = {
    "launch": ("results", "export/static_transform.launch.py"),
    "command": ("results", "export/static_transform.sh"),
    "pose_yaml": ("results", "export/camera_pose.yaml"),
    "controller": ("results", "export/controller.yaml"),
    "readme": ("results", "export/README.txt"),
    "arm_correction": ("results", "export/arm_correction.yaml"),
}
RULES = {
    "detect": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "points": ("results", "points.csv"),
        "detection_poses": ("results", "detection_poses.csv"),
        "figures": ("results", "detect_figures.json"),
    },
    "intrinsics": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "points": ("results", "points.csv"),
        "camera_json": ("results", "camera.json"),
        "figures": ("results", "intrinsics_figures.json"),
    },
    "calibrate": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "points": ("results", "points.csv"),
        "calibration": ("results", "calibration.json"),
        "ros": ("results", "camera_pose.ros.yaml"),
        "matrix": ("results", "camera_pose.txt"),
        "figures": ("results", "calibrate_figures.json"),
        **EXPORT,
    },
    "thesis_calibration": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "calibration": ("results", "calibration.json"),
        "positions": ("results", "positions.csv"),
        "pose_positions": ("results", "pose_positions.csv"),
        "incremental": ("results", "incremental.csv"),
        "thesis": ("results", "thesis.json"),
        "figures": ("results", "thesis_figures.json"),
    },
    "thesis_static": {
        "session_yaml": ("raw", "session.yaml"),
        "frames": ("results", "frames.csv"),
        "positions": ("results", "positions.csv"),
        "pose_positions": ("results", "pose_positions.csv"),
        "figures": ("results", "thesis_figures.json"),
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
