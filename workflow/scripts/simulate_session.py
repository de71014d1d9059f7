"""One declared simulated session, rendered into data/raw/<session>/ (snakemake `script:` of rule simulate_session)."""

from spotcal.rule import run

run("spotcal.sim.stage:simulate_session", snakemake)  # noqa: F821
