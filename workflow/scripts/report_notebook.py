"""Execute the report notebook for one session (snakemake `script:`; progress goes to the log)."""

import logging
from pathlib import Path

from spotcal.report import execute_notebook

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO,  # noqa: F821
                    format="%(asctime)s %(name)s %(message)s")
params = snakemake.params  # noqa: F821
execute_notebook(snakemake.input.notebook, snakemake.output[0],  # noqa: F821
                 {"session": params.session, "results_dir": str(Path(params.results_dir).resolve()),
                  "raw_dir": str(Path(params.raw_dir).resolve())})
