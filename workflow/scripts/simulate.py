"""One declared simulated session (snakemake `script:` of rule simulate_session)."""

import logging
from pathlib import Path

from spotcal.sim import simulate_session

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO)  # noqa: F821
spec = dict(snakemake.params.spec)  # noqa: F821
scenario, seed = spec.pop("scenario"), spec.pop("seed", 0)
folder = simulate_session(Path(snakemake.output.session_yaml).parent, scenario, seed, **spec)  # noqa: F821
frames = len(list((folder / "frames").glob("*.png")))
logging.info("%s: scenario %s, seed %d, options %s: %d frames", folder, scenario, seed, spec, frames)
