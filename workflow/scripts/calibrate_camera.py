"""calibration.json, incremental.csv and camera_in_base.{ros.yaml,txt} of one session
(snakemake `script:` of rule calibrate_camera)."""

from spotcal.rule import run

run("spotcal.calibrate.stage:calibrate_camera", snakemake)  # noqa: F821
