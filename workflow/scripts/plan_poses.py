"""plan.csv, the convergence plot and plan_figures.json of one calibration session (snakemake `script:`)."""

import logging
from pathlib import Path

from spotcal.plan.planner import Target
from spotcal.plan_cli import plan_stage

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO)  # noqa: F821
inp, out, params = snakemake.input, snakemake.output, snakemake.params  # noqa: F821
lines = plan_stage(Path(inp.session_yaml).parent, Path(out.plan).parent, out.plan, params.poses,
                   Target(params.target_mm, params.target_deg), params.seed, params.candidates)
logging.info("\n".join(lines))
