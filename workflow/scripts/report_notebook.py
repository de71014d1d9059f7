"""The report notebook of one session, executed (progress goes to the log)
(snakemake `script:` of rule report_notebook)."""

from spotcal.report.stage import report_notebook
from spotcal.rule import run

run(report_notebook, snakemake)  # noqa: F821
