"""results/index.html linking every session's report (snakemake `script:` of rule index)."""

from spotcal.report.stage import index
from spotcal.rule import run

run(index, snakemake)  # noqa: F821
