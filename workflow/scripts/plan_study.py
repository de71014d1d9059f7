"""The simulated planning study, results/plan_study/ (snakemake `script:` of rule plan_study)."""

from spotcal.rule import run

run("spotcal.plan.stage:plan_study", snakemake)  # noqa: F821
