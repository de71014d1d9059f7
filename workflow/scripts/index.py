"""Write results/index.html linking every session's report (snakemake `script:`)."""

import logging

from spotcal.report import write_index

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO)  # noqa: F821
params = snakemake.params  # noqa: F821
write_index(snakemake.output[0], params.sessions, params.results_dir, params.raw_dir)
logging.info("wrote %s for %d sessions", snakemake.output[0], len(params.sessions))  # noqa: F821
