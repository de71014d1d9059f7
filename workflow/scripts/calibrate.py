"""calibration.json, the camera's pose as ROS YAML and 4x4 text, the export files and the
calibrate figures of one calibration session, any target, either setup
(snakemake `script:` of rule calibrate)."""

from spotcal.rule import run

run("spotcal.calibrate.stage:calibrate", snakemake)  # noqa: F821
