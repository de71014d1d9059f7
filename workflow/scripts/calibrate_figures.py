"""Fig. 22-25, Table 1 and calibrate_figures.json of one session (snakemake `script:` of rule calibrate_figures)."""

from spotcal.rule import run

run("spotcal.calibrate.figures_stage:calibrate_figures", snakemake)  # noqa: F821
