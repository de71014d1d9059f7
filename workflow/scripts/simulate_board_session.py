"""One declared simulated board session (spotcal-session/2), rendered into data/raw/<session>/
(snakemake `script:` of rule simulate_board_session)."""

from spotcal.rule import run
from spotcal.sim.stage import simulate_board_session

run(simulate_board_session, snakemake)  # noqa: F821
