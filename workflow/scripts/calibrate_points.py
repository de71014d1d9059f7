"""calibration.json of a session of any target and either setup
(snakemake `script:` of rule calibrate_points)."""

from spotcal.calibrate.stage import calibrate_points
from spotcal.rule import run

run(calibrate_points, snakemake)  # noqa: F821
