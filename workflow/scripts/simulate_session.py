"""One declared simulated session, rendered into data/raw/<session>/ (snakemake `script:` of rule simulate_session)."""

from spotcal.rule import run
from spotcal.sim.stage import simulate_session

run(simulate_session, snakemake)  # noqa: F821
