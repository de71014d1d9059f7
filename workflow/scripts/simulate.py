"""One declared simulated session, any target, rendered into data/raw/<session>/
(snakemake `script:` of rule simulate)."""

from spotcal.rule import run

run("spotcal.sim.stage:simulate", snakemake)  # noqa: F821
