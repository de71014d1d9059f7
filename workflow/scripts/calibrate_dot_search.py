"""Table 2 (dot search) of a static session and dot_search_figures.json (snakemake `script:`)."""

import logging
from pathlib import Path

from spotcal.calibrate.stages import dot_search_stage

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO)  # noqa: F821
inp, out = snakemake.input, snakemake.output  # noqa: F821
written = dot_search_stage(Path(inp.session_yaml).parent, inp.pose_positions, inp.calibration, Path(out[0]).parent)
logging.info("wrote %s", written)
