"""accuracy.json of a simulated session: true error of every method, ideal bound (snakemake `script:`)."""

import logging
from pathlib import Path

from spotcal.calibrate.stages import accuracy_stage

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO)  # noqa: F821
inp, out = snakemake.input, snakemake.output  # noqa: F821
logging.info("wrote %s", accuracy_stage(Path(inp.session_yaml).parent, inp.frames, Path(out[0]).parent))
