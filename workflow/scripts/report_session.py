"""The report notebook of one session, executed (progress goes to the log) and rendered as
results/<session>/report.html (snakemake `script:` of rule report_session)."""

from spotcal.rule import run

run("spotcal.report.stage:report_session", snakemake)  # noqa: F821
