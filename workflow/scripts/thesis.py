"""The thesis's analysis of one four-dot session: the Nelder–Mead positions, Fig. 13–18 and, as
the session has them, methods 1–3, the incremental PnP, Table 1–2 and Fig. 22–25
(snakemake `script:` of rules thesis_calibration and thesis_static)."""

from spotcal.rule import run

run("spotcal.thesis.stage:thesis_analysis", snakemake)  # noqa: F821
