"""plan.csv, the convergence plot and plan_figures.json of one calibration session
(snakemake `script:` of rule plan_poses)."""

from spotcal.rule import run

run("spotcal.plan.stage:plan_poses", snakemake)  # noqa: F821
