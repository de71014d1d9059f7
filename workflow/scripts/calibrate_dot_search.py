"""Table 2 (dot search) of a static session and dot_search_figures.json
(snakemake `script:` of rule calibrate_dot_search)."""

from spotcal.calibrate.figures_stage import calibrate_dot_search
from spotcal.rule import run

run(calibrate_dot_search, snakemake)  # noqa: F821
