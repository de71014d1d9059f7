"""accuracy.json of a session of any target with truth
(snakemake `script:` of rule calibrate_points_accuracy)."""

from spotcal.rule import run

run("spotcal.calibrate.stage:calibrate_points_accuracy", snakemake)  # noqa: F821
