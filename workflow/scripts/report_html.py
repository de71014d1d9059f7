"""One executed report notebook as results/<session>/report.html (snakemake `script:` of rule report_html)."""

from spotcal.report.stage import report_html
from spotcal.rule import run

run(report_html, snakemake)  # noqa: F821
