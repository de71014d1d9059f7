"""results/index.html linking every session's report (snakemake `script:` of rule index)."""

from spotcal.rule import run

run("spotcal.report.stage:index", snakemake)  # noqa: F821
