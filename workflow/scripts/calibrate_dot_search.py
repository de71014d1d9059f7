"""Table 2 (dot search) of a static session and dot_search_figures.json
(snakemake `script:` of rule calibrate_dot_search)."""

from spotcal.rule import run

run("spotcal.calibrate.figures_stage:calibrate_dot_search", snakemake)  # noqa: F821
