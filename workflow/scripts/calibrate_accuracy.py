"""accuracy.json of a session with truth: true error of every method, ideal bounds
(snakemake `script:` of rule calibrate_accuracy)."""

from spotcal.calibrate.stage import calibrate_accuracy
from spotcal.rule import run

run(calibrate_accuracy, snakemake)  # noqa: F821
