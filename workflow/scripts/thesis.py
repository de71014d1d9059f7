"""The thesis's analysis of one static four-dot session: the Nelder–Mead positions, Fig. 13–18 and,
where it names a calibration, Table 2 (snakemake `script:` of rule thesis_static; a calibration
session's runs in its calibration job, workflow/scripts/calibrate.py)."""

from spotcal.rule import run

run("spotcal.thesis.stage:thesis_analysis", snakemake)  # noqa: F821
