"""calibration.json, incremental.csv and camera_in_base.{ros.yaml,txt} of one session (snakemake `script:`)."""

import logging
from pathlib import Path

from spotcal.calibrate.stages import calibrate_stage

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO)  # noqa: F821
inp, out = snakemake.input, snakemake.output  # noqa: F821
written = calibrate_stage(Path(inp.session_yaml).parent, inp.frames, inp.pose_positions, Path(out.calibration).parent)
logging.info("wrote %s", ", ".join(map(str, written)))
