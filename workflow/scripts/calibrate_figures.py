"""Fig. 22-25, Table 1 and calibrate_figures.json of one session (snakemake `script:` of rule calibrate_figures)."""

from spotcal.calibrate.figures_stage import calibrate_figures
from spotcal.rule import run

run(calibrate_figures, snakemake)  # noqa: F821
