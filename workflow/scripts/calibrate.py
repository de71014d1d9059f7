"""calibration.json, the camera's pose as ROS YAML and 4x4 text, the export files and the
calibrate figures of one calibration session, any target, either setup, and as the rule has
them the thesis's analysis and the next poses (snakemake `script:` of rules calibrate,
calibrate_plan, calibrate_thesis and calibrate_thesis_plan)."""

from spotcal.rule import run

run("spotcal.jobs:calibrate_session", snakemake)  # noqa: F821
