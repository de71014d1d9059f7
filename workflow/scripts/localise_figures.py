"""The localise figures and localise_figures.json of one session (snakemake `script:`)."""

import logging
from pathlib import Path

import pandas as pd

from spotcal.localise_cli import figure_outputs
from spotcal.localise_tables import read_ok_frames
from spotcal.problems import guard
from spotcal.session import load_session

logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO)  # noqa: F821
inp, out = snakemake.input, snakemake.output  # noqa: F821
results = Path(out[0]).parent
with guard("localise", results / "problems.csv", results.name):
    session = load_session(Path(inp.session_yaml).parent)
    frames = read_ok_frames(inp.frames)
    positions, poses = pd.read_csv(inp.positions), pd.read_csv(inp.pose_positions)
    figure_outputs(session, frames, positions, poses, results)
logging.info("wrote %s", out[0])
