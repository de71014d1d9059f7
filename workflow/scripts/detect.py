"""frames.csv, detection_poses.csv and the detect figures of one session (snakemake `script:`)."""

import logging
from pathlib import Path

from spotcal.detect.stage import run_detect

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO,  # noqa: F821
                    format="%(asctime)s %(name)s: %(message)s")
inp, out = snakemake.input, snakemake.output  # noqa: F821
frames, poses = run_detect(Path(inp.session_yaml).parent, Path(out.frames).parent)
logging.info("%d of %d frames ok, %d of %d poses ok", (frames["status"] == "ok").sum(), len(frames),
             (poses["status"] == "ok").sum(), len(poses))
