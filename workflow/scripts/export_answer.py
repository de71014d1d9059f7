"""The answer for robot software: results/<session>/export/
(snakemake `script:` of rule export_answer)."""

from spotcal.rule import run

run("spotcal.export.stage:export_answer", snakemake)  # noqa: F821
