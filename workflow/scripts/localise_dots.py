"""positions.csv and pose_positions.csv of one session (snakemake `script:`)."""

import logging
from pathlib import Path

from spotcal.localise_cli import localise_outputs
from spotcal.problems import guard

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO)  # noqa: F821
inp, out = snakemake.input, snakemake.output  # noqa: F821
results = Path(out.positions).parent
with guard("localise", results / "problems.csv", results.name):
    _, _, positions, poses = localise_outputs(Path(inp.session_yaml).parent, inp.frames, results)
logging.info("%d frames, %d poses localised", len(positions), len(poses))
