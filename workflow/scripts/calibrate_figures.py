"""Fig. 22-25, Table 1 and calibrate_figures.json of one session (snakemake `script:`)."""

import logging
from pathlib import Path

from spotcal.calibrate.stages import figures_stage

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO)  # noqa: F821
inp, out = snakemake.input, snakemake.output  # noqa: F821
logging.info("wrote %s", figures_stage(Path(inp.session_yaml).parent, inp.pose_positions, Path(out[0]).parent))
