"""calibration.json, incremental.csv and camera_in_base.{ros.yaml,txt} of one session
(snakemake `script:` of rule calibrate_camera)."""

from spotcal.calibrate.stage import calibrate_camera
from spotcal.rule import run

run(calibrate_camera, snakemake)  # noqa: F821
