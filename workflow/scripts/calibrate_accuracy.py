"""accuracy.json of a session with truth: true error of every method, ideal bounds
(snakemake `script:` of rule calibrate_accuracy)."""

from spotcal.rule import run

run("spotcal.calibrate.stage:calibrate_accuracy", snakemake)  # noqa: F821
