"""Render one executed report notebook to results/<session>/report.html (snakemake `script:`)."""

import logging

from spotcal.report import render_html

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO)  # noqa: F821
render_html(snakemake.input[0], snakemake.output[0])  # noqa: F821
logging.info("wrote %s", snakemake.output[0])  # noqa: F821
