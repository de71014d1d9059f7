"""calibration.json of a session of any target and either setup
(snakemake `script:` of rule calibrate_points)."""

from spotcal.rule import run

run("spotcal.calibrate.stage:calibrate_points", snakemake)  # noqa: F821
