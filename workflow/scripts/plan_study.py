"""The simulated planning study, results/plan_study/ (snakemake `script:`)."""

import logging
from pathlib import Path

from spotcal.plan.study_outputs import write_study

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO)  # noqa: F821
params = snakemake.params  # noqa: F821
write_study(Path(snakemake.output.manifest).parent, params.seeds, snakemake.threads, params.criterion)  # noqa: F821
