"""One declared simulated board session (spotcal-session/2), rendered into data/raw/<session>/
(snakemake `script:` of rule simulate_board_session)."""

from spotcal.rule import run

run("spotcal.sim.stage:simulate_board_session", snakemake)  # noqa: F821
